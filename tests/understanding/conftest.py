import pytest

from vta_runtime.understanding import DialogContext, Parser, load_domain


@pytest.fixture(scope="session")
def domain():
    return load_domain("home_robot")


@pytest.fixture
def parser(domain):
    return Parser(domain)


@pytest.fixture
def ctx():
    return DialogContext()
