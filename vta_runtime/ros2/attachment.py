"""The attachment rmw_zenoh sends with every publication, service request and reply.

Serialized with zenoh-ext's serializer, as rmw_zenoh_cpp (Jazzy) writes it: the sequence number
(int64, little endian), the source timestamp in ns since the epoch (int64), then the 16-byte GID
as a sequence (its length as a LEB128 varint, then the bytes). A service reply carries the request's
sequence number and GID back with a new timestamp; that is how a client matches replies.
"""
from __future__ import annotations

import struct
import time
import uuid
from dataclasses import dataclass

GID_SIZE = 16  # RMW_GID_STORAGE_SIZE in Jazzy


class AttachmentError(ValueError):
    """Bytes that are not an rmw_zenoh attachment."""


def new_gid() -> bytes:
    """A fresh, unique 16-byte GID for one endpoint."""
    return uuid.uuid4().bytes


@dataclass(frozen=True)
class Attachment:
    """Sequence number, source timestamp (ns) and the sender's GID."""

    sequence_number: int
    timestamp_ns: int
    gid: bytes

    @classmethod
    def now(cls, sequence_number: int, gid: bytes) -> "Attachment":
        return cls(sequence_number, time.time_ns(), gid)

    def encode(self) -> bytes:
        n, size = len(self.gid), b""
        while True:  # LEB128
            byte, n = n & 0x7F, n >> 7
            size += bytes([byte | (0x80 if n else 0)])
            if not n:
                break
        return struct.pack("<qq", self.sequence_number, self.timestamp_ns) + size + self.gid

    @classmethod
    def decode(cls, data: bytes) -> "Attachment":
        if len(data) < 17:
            raise AttachmentError(f"attachment of {len(data)} bytes (at least 17 expected)")
        seq, ts = struct.unpack_from("<qq", data)
        n, shift, i = 0, 0, 16
        while True:
            if i >= len(data) or shift > 28:
                raise AttachmentError("attachment: bad GID length")
            byte = data[i]
            n |= (byte & 0x7F) << shift
            i, shift = i + 1, shift + 7
            if not byte & 0x80:
                break
        if len(data) != i + n:
            raise AttachmentError(f"attachment: GID of {n} bytes announced, {len(data) - i} present")
        return cls(seq, ts, bytes(data[i:]))
