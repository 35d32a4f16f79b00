"""Vectorised protobuf encoding of fixed-shape numeric steps, with a schema Foxglove can decode.

Every numeric feature becomes one protobuf field. Arrays are packed repeated fields of fixed-width
types (``float``, ``double``, ``sfixed32``, ``sfixed64``, ``bool``) or ``bytes`` for uint8, so each
field's wire encoding is a constant header followed by the array's little-endian bytes. That makes
every step message of an episode the same length, and a whole episode encodes and decodes as one
(T, L) byte matrix instead of a Python loop over fields.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from google.protobuf import descriptor_pb2

from gri_data.errors import CorruptEpisodeError, FeatureMismatchError
from gri_data.features import Feature

_FDP = descriptor_pb2.FieldDescriptorProto
#: numpy dtype -> (protobuf type, wire type of one scalar, little-endian dtype on the wire)
_TYPES: dict[str, tuple[int, int, str]] = {
    "float32": (_FDP.TYPE_FLOAT, 5, "<f4"),
    "float64": (_FDP.TYPE_DOUBLE, 1, "<f8"),
    "int32": (_FDP.TYPE_SFIXED32, 5, "<i4"),
    "int64": (_FDP.TYPE_SFIXED64, 1, "<i8"),
    "bool": (_FDP.TYPE_BOOL, 0, "u1"),
    "uint8": (_FDP.TYPE_BYTES, 2, "u1"),
}


def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        low = value & 0x7F
        value >>= 7
        if value:
            out.append(low | 0x80)
        else:
            out.append(low)
            return bytes(out)


def field_name(key: str) -> str:
    """The protobuf field name of a feature key (``observation.state`` -> ``observation_state``)."""
    return key.replace(".", "_")


@dataclass(frozen=True)
class _Field:
    key: str
    feature: Feature
    header: bytes
    wire_dtype: str
    count: int

    @property
    def size(self) -> int:
        return len(self.header) + self.count * np.dtype(self.wire_dtype).itemsize


class StepCodec:
    """Encodes and decodes (T, ...) columns as T protobuf messages of one message type."""

    def __init__(self, message_name: str, features: Mapping[str, Feature]) -> None:
        """Lay out one field per feature, in sorted key order.

        Args:
            message_name: Fully qualified protobuf name, e.g. ``gri_data.Step``.
            features: The numeric features to encode (no cameras).

        Raises:
            FeatureMismatchError: if a dtype has no exact protobuf encoding.
        """
        self.message_name = message_name
        self.fields: list[_Field] = []
        names = set()
        for number, key in enumerate(sorted(features), start=1):
            feat = features[key]
            if feat.dtype not in _TYPES:
                raise FeatureMismatchError(
                    f"feature '{key}' has dtype {feat.dtype}, which the MCAP store cannot encode "
                    f"exactly; use one of {', '.join(_TYPES)}"
                )
            names.add(field_name(key))
            self.fields.append(self._layout(number, key, feat))
        if len(names) != len(self.fields):
            raise FeatureMismatchError(f"feature keys collide after '.' -> '_': {sorted(features)}")
        self.message_size = sum(f.size for f in self.fields)

    @staticmethod
    def _layout(number: int, key: str, feat: Feature) -> _Field:
        _, scalar_wire, wire_dtype = _TYPES[feat.dtype]
        count = int(np.prod(feat.shape)) if feat.shape else 1
        if feat.shape or feat.dtype == "uint8":
            width = np.dtype(wire_dtype).itemsize
            header = _varint(number << 3 | 2) + _varint(count * width)
        else:
            header = _varint(number << 3 | scalar_wire)
        return _Field(key, feat, header, wire_dtype, count)

    def file_descriptor_set(self) -> bytes:
        """The serialised ``FileDescriptorSet`` for the MCAP schema record."""
        package, _, name = self.message_name.rpartition(".")
        proto = descriptor_pb2.FileDescriptorProto(
            name=f"{self.message_name.replace('.', '/')}.proto", package=package, syntax="proto3"
        )
        message = proto.message_type.add(name=name)
        for number, f in enumerate(self.fields, start=1):
            pb_type = _TYPES[f.feature.dtype][0]
            repeated = bool(f.feature.shape) and f.feature.dtype != "uint8"
            message.field.add(
                name=field_name(f.key),
                number=number,
                type=pb_type,
                label=_FDP.LABEL_REPEATED if repeated else _FDP.LABEL_OPTIONAL,
            )
        return descriptor_pb2.FileDescriptorSet(file=[proto]).SerializeToString()

    def encode(self, columns: Mapping[str, np.ndarray]) -> np.ndarray:
        """Encode T steps.

        Args:
            columns: One (T, ...) array per feature.

        Returns:
            A (T, message_size) uint8 matrix; row t is the serialised message of step t.
        """
        length = len(columns[self.fields[0].key]) if self.fields else 0
        parts = []
        for f in self.fields:
            values = np.ascontiguousarray(columns[f.key], dtype=f.wire_dtype).reshape(length, -1)
            parts.append(np.broadcast_to(np.frombuffer(f.header, np.uint8), (length, len(f.header))))
            parts.append(values.view(np.uint8).reshape(length, -1))
        if not parts:
            return np.zeros((length, 0), np.uint8)
        return np.concatenate(parts, axis=1)

    def decode(self, messages: list[bytes], where: str) -> dict[str, np.ndarray]:
        """Decode messages written by :meth:`encode` back to (T, ...) columns, bit-exactly.

        Raises:
            CorruptEpisodeError: if a message does not have the expected layout.
        """
        length = len(messages)
        if any(len(m) != self.message_size for m in messages):
            raise CorruptEpisodeError(
                f"{where}: a {self.message_name} message has an unexpected size; the file was "
                "not written by this version of gri-data or is damaged"
            )
        matrix = np.frombuffer(b"".join(messages), np.uint8).reshape(length, self.message_size)
        out: dict[str, np.ndarray] = {}
        offset = 0
        for f in self.fields:
            head = matrix[:, offset : offset + len(f.header)]
            if length and not np.all(head == np.frombuffer(f.header, np.uint8)):
                raise CorruptEpisodeError(f"{where}: field '{f.key}' has a damaged header")
            offset += len(f.header)
            width = f.size - len(f.header)
            raw = np.ascontiguousarray(matrix[:, offset : offset + width])
            offset += width
            values = raw.view(f.wire_dtype).astype(f.feature.dtype, copy=False)
            out[f.key] = values.reshape((length, *f.feature.shape))
        return out
