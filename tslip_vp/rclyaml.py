"""YAML read as rcl reads a parameter file, so the command line and the nodes see the
same values: libyaml's structure, then rcl_yaml_param_parser's typing of each scalar.

Light on purpose (no numpy, no ROS): the command line imports it to parse its arguments.
"""
from __future__ import annotations

import ctypes
import re
from pathlib import Path
from typing import Any

import yaml


class ConfigError(ValueError):
    """A scenario file that cannot be used; the message says which file and why."""


_libc = ctypes.CDLL(None, use_errno=True)
_libc.strtoll.restype, _libc.strtoll.argtypes = (
    ctypes.c_longlong, [ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p), ctypes.c_int])
_libc.strtod.restype, _libc.strtod.argtypes = (
    ctypes.c_double, [ctypes.c_char_p, ctypes.POINTER(ctypes.c_char_p)])
_TRUE = {"Y", "y", "yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON"}
_FALSE = {"N", "n", "no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF"}
_SPECIAL_FLOATS = {".nan": float("nan"), ".NaN": float("nan"), ".NAN": float("nan")}
for _s in (".inf", ".Inf", ".INF"):
    _SPECIAL_FLOATS[_s] = _SPECIAL_FLOATS["+" + _s] = float("inf")
    _SPECIAL_FLOATS["-" + _s] = float("-inf")


def _whole(fn, raw: bytes, *args):
    """fn(raw) if it reads all of raw without a range error (errno), else None."""
    buf = ctypes.create_string_buffer(raw)
    end = ctypes.c_char_p()
    ctypes.set_errno(0)
    v = fn(buf, ctypes.byref(end), *args)
    consumed = ctypes.cast(end, ctypes.c_void_p).value - ctypes.addressof(buf)
    if ctypes.get_errno() != 0 or consumed != len(raw) or not raw:
        return None
    return v


# the common spellings, read by Python exactly as strtoll/strtod read them (both round
# correctly; no leading zero: strtoll's base 0 reads 010 as octal; at most 18 digits and a
# two-digit exponent, so no range error): the sweeps read files by the hundred
_PLAIN_INT = re.compile(r"[+-]?(?:0|[1-9][0-9]{0,17})")
_PLAIN_FLOAT = re.compile(r"[+-]?[0-9]{1,18}\.[0-9]{1,20}(?:[eE][+-]?[0-9]{1,2})?")


def rcl_scalar(text: str):
    """A plain (unquoted) YAML scalar as rcl_yaml_param_parser types it."""
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if _PLAIN_INT.fullmatch(text):
        return int(text)
    if _PLAIN_FLOAT.fullmatch(text):
        return float(text)
    return _rcl_scalar_c(text)


def _rcl_scalar_c(text: str):
    """rcl_scalar by the C library's strtoll/strtod, as rcl calls them."""
    raw = text.encode()
    if b"\0" in raw:
        return text
    i = _whole(_libc.strtoll, raw, 0)
    if i is not None:
        return int(i)
    if text in _SPECIAL_FLOATS:
        return _SPECIAL_FLOATS[text]
    f = _whole(_libc.strtod, raw)
    if f is not None:
        return float(f)
    return text


class _RclLoader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):
    """libyaml's parser (rcl's own; PyYAML's Python one if PyYAML was built without it,
    ~7x slower: sweeps load files by the hundred) with rcl's typing of scalars; mapping
    keys stay strings."""

    def construct_mapping(self, node, deep=False):
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode):
                key_node.tag = "tag:yaml.org,2002:str"
        return super().construct_mapping(node, deep)


def _rcl_construct(loader, node):
    return rcl_scalar(loader.construct_scalar(node))


def _any_tag(loader, suffix, node):
    """rcl honours no tag but !!str: a tagged node (launch_ros writes !!python/tuple) is
    read by its kind."""
    if isinstance(node, yaml.ScalarNode):
        return _rcl_construct(loader, node)
    if isinstance(node, yaml.SequenceNode):
        return loader.construct_sequence(node, deep=True)
    return loader.construct_mapping(node, deep=True)


_RclLoader.yaml_implicit_resolvers = {}
_RclLoader.add_implicit_resolver("tag:tslip_vp,rcl", re.compile(r"(?s).*"), None)
for _tag in ("tag:tslip_vp,rcl", "tag:yaml.org,2002:null", "tag:yaml.org,2002:bool",
             "tag:yaml.org,2002:int", "tag:yaml.org,2002:float", "tag:yaml.org,2002:timestamp"):
    _RclLoader.add_constructor(_tag, _rcl_construct)
_RclLoader.add_multi_constructor("", _any_tag)


def loads(text: str, where: str = "the document"):
    """Parse YAML text as rcl does (ConfigError on a syntax error)."""
    try:
        return yaml.load(text, Loader=_RclLoader)
    except yaml.YAMLError as e:
        first = " ".join(str(e).split())
        raise ConfigError(f"{where} is not valid YAML: {first}") from None


def read_yaml(path) -> Any:
    """A parameter file's document, read as rcl reads it; ConfigError for a missing,
    unreadable, binary or malformed file."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"{str(path)!r} does not exist" if not path.exists()
                          else f"{str(path)!r} is not a file")
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ConfigError(f"{str(path)!r} cannot be read: {e.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ConfigError(f"{str(path)!r} is not a text file (not UTF-8 at byte "
                          f"{e.start})") from None
    if "\0" in text:
        raise ConfigError(f"{str(path)!r} is not a text file (it holds NUL bytes)")
    return loads(text, repr(str(path)))



def positive_int(text: str, lo: int = 1) -> int:
    """argparse type: an integer >= 1 (>= lo), read as rcl reads a number (1e3 is a double)."""
    import argparse
    v = rcl_scalar(text)
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer >= {lo}")
    return v


def nonneg_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    return positive_int(text, lo=0)
