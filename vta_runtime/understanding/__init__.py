"""Understanding: declarative domain grammars, an ASR-robust parser, a calibrated decision and dialog state."""
from .context import DialogContext, Mention
from .dialog import DialogManager, DialogSettings, DialogTurn
from .domain import Domain, DomainError, load_domain
from .parser import ParseOutcome, Parser, ParserSettings
from .rhino import import_rhino

__all__ = ["load_domain", "Domain", "DomainError", "Parser", "ParserSettings", "ParseOutcome", "DialogContext",
           "Mention", "DialogManager", "DialogSettings", "DialogTurn", "import_rhino"]
