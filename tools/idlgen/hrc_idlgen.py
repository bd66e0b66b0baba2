#!/usr/bin/env python3
"""hrc_idlgen: generate plain C++20 structs + XCDR1 type support from the hrc IDL subset.

Usage: hrc_idlgen.py --out-dir DIR [-I DIR]... [--all-types] FILE.idl...

For each X.idl it writes DIR/hrc_idl/X.hpp, X.cpp, X_samples.hpp, X_samples.cpp, X_json.hpp, X_json.cpp
(nlohmann::json conversions); with --all-types also DIR/hrc_idl/{all_types,all_samples,all_json,type_list}.hpp;
DIR/hrc_idl/samples.hpp and json_base.hpp always. See docs/idl.md for the accepted subset and rules.
Standard library only.
"""
from __future__ import annotations

import argparse
import os
import re
import sys
from dataclasses import dataclass, field
from typing import Optional


class IdlError(Exception):
    """A user-facing error: 'file:line:col: error: message'."""


# --------------------------------------------------------------------------------------------- lexer
@dataclass
class Tok:
    kind: str  # 'id', 'int', 'str', 'punct', 'topic', 'eof'
    text: str
    file: str
    line: int
    col: int

    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


PUNCT2 = ("::",)
PUNCT1 = set("{}();<>[],:=@-+*/")
TOPIC_MARK = re.compile(r"^\s*@hrc:topic\s*$")
HRC_DIRECTIVE = re.compile(r"^\s*@hrc:(\S*)")


def lex(text: str, fname: str) -> list[Tok]:
    toks: list[Tok] = []
    i, line, col, n = 0, 1, 1, len(text)

    def adv(k: int) -> None:
        nonlocal i, line, col
        for _ in range(k):
            if text[i] == "\n":
                line += 1
                col = 1
            else:
                col += 1
            i += 1

    while i < n:
        c = text[i]
        if c in " \t\r\n":
            adv(1)
        elif text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            body = text[i + 2:j]
            if TOPIC_MARK.match(body):
                toks.append(Tok("topic", "@hrc:topic", fname, line, col))
            elif HRC_DIRECTIVE.match(body):
                raise IdlError(f"{fname}:{line}:{col}: error: unknown hrc directive "
                               f"'@hrc:{HRC_DIRECTIVE.match(body).group(1)}' (only '// @hrc:topic' exists)")
            adv(j - i)
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            if j < 0:
                raise IdlError(f"{fname}:{line}:{col}: error: unterminated /* comment")
            adv(j + 2 - i)
        elif c == "#":
            j = text.find("\n", i)
            j = n if j < 0 else j
            directive = text[i:j].strip()
            m = re.match(r'#\s*include\s+"([^"]+)"\s*$', directive) or re.match(
                r"#\s*include\s+<([^>]+)>\s*$", directive)
            if m:
                toks.append(Tok("include", m.group(1), fname, line, col))
            elif not re.match(r"#\s*(pragma|ifndef|ifdef|define|endif)\b", directive):
                raise IdlError(f"{fname}:{line}:{col}: error: unsupported preprocessor directive "
                               f"'{directive}' (only #include and include guards are accepted)")
            adv(j - i)
        elif c.isalpha() or c == "_":
            j = i
            while j < n and (text[j].isalnum() or text[j] == "_"):
                j += 1
            toks.append(Tok("id", text[i:j], fname, line, col))
            adv(j - i)
        elif c.isdigit():
            m = re.match(r"0[xX][0-9a-fA-F]+|\d+(\.\d*)?([eE][-+]?\d+)?", text[i:])
            lit = m.group(0)
            if "." in lit or "e" in lit.lower() and not lit.lower().startswith("0x"):
                raise IdlError(f"{fname}:{line}:{col}: error: floating-point literal '{lit}' is not "
                               f"supported (constants must be integers)")
            j = i + len(lit)
            if j < n and (text[j].isalpha() or text[j] == "_"):
                raise IdlError(f"{fname}:{line}:{col}: error: malformed number '{text[i:j + 1]}'")
            toks.append(Tok("int", lit, fname, line, col))
            adv(len(lit))
        elif c == '"':
            j = text.find('"', i + 1)
            if j < 0 or "\n" in text[i:j]:
                raise IdlError(f"{fname}:{line}:{col}: error: unterminated string literal")
            toks.append(Tok("str", text[i + 1:j], fname, line, col))
            adv(j + 1 - i)
        elif text.startswith("::", i):
            toks.append(Tok("punct", "::", fname, line, col))
            adv(2)
        elif c in PUNCT1:
            toks.append(Tok("punct", c, fname, line, col))
            adv(1)
        else:
            raise IdlError(f"{fname}:{line}:{col}: error: unexpected character {c!r}")
    toks.append(Tok("eof", "<end of file>", fname, line, col))
    return toks


# --------------------------------------------------------------------------------------------- model
# name -> (C++ type, XCDR1 size/alignment, minimum value, maximum value as C++ expression or None)
PRIMITIVES = {
    "boolean": ("bool", 1),
    "char": ("char", 1),
    "octet": ("std::uint8_t", 1),
    "short": ("std::int16_t", 2),
    "unsigned short": ("std::uint16_t", 2),
    "long": ("std::int32_t", 4),
    "unsigned long": ("std::uint32_t", 4),
    "long long": ("std::int64_t", 8),
    "unsigned long long": ("std::uint64_t", 8),
    "float": ("float", 4),
    "double": ("double", 8),
}

CPP_KEYWORDS = set("""alignas alignof and and_eq asm auto bitand bitor bool break case catch char char8_t char16_t
char32_t class compl concept const consteval constexpr constinit const_cast continue co_await co_return co_yield
decltype default delete do double dynamic_cast else enum explicit export extern false float for friend goto if
inline int long mutable namespace new noexcept not not_eq nullptr operator or or_eq private protected public
register reinterpret_cast requires return short signed sizeof static static_assert static_cast struct switch
template this thread_local throw true try typedef typeid typename union unsigned using virtual void volatile
wchar_t while xor xor_eq""".split())

IDL_KEYWORDS = set("""module struct enum const sequence string boolean char octet short long unsigned float double
union typedef interface wstring wchar any fixed native switch case default valuetype""".split())


@dataclass
class Prim:
    name: str

    @property
    def cpp(self) -> str:
        return PRIMITIVES[self.name][0]

    @property
    def size(self) -> int:
        return PRIMITIVES[self.name][1]


@dataclass
class Str:
    bound: Optional[int]


@dataclass
class Seq:
    elem: object
    bound: Optional[int]


@dataclass
class Arr:
    elem: object
    dims: list[int]


@dataclass
class EnumDef:
    name: str
    scope: list[str]
    enumerators: list[str]
    file: str
    line: int

    @property
    def full(self) -> str:
        return "::".join(self.scope + [self.name])


@dataclass
class Member:
    name: str
    type: object
    key: bool
    tok: Tok


@dataclass
class StructDef:
    name: str
    scope: list[str]
    members: list[Member]
    topic: bool
    file: str
    line: int

    @property
    def full(self) -> str:
        return "::".join(self.scope + [self.name])

    @property
    def keyed(self) -> bool:
        return any(m.key for m in self.members)


@dataclass
class ConstDef:
    name: str
    scope: list[str]
    cpp_type: str
    value: int


@dataclass
class IdlFile:
    path: str
    includes: list[str] = field(default_factory=list)  # resolved paths
    items: list[object] = field(default_factory=list)  # EnumDef / StructDef / ConstDef in order


# --------------------------------------------------------------------------------------------- parser
class Parser:
    def __init__(self, include_dirs: list[str]):
        self.include_dirs = include_dirs
        self.files: dict[str, IdlFile] = {}
        self.symbols: dict[str, object] = {}  # full name -> EnumDef/StructDef/ConstDef
        self.modules: set[str] = set()
        self.enumerators: dict[str, EnumDef] = {}
        self._stack: list[str] = []

    # file handling -----------------------------------------------------------------------------
    def parse_file(self, path: str) -> IdlFile:
        path = os.path.realpath(path)
        if path in self.files:
            return self.files[path]
        if path in self._stack:
            raise IdlError(f"{path}: error: circular #include")
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise IdlError(f"{path}: error: cannot read: {e.strerror}") from None
        self._stack.append(path)
        idl = IdlFile(path)
        saved = (getattr(self, "toks", None), getattr(self, "pos", 0), getattr(self, "cur_file", None))
        self.toks, self.pos, self.cur_file = lex(text, path), 0, idl
        self._definitions(idl, [], top=True)
        self.toks, self.pos, self.cur_file = saved
        self._stack.pop()
        self.files[path] = idl
        return idl

    def _resolve_include(self, tok: Tok, base_file: str) -> str:
        cands = [os.path.join(os.path.dirname(base_file), tok.text)] + [os.path.join(d, tok.text)
                                                                        for d in self.include_dirs]
        for c in cands:
            if os.path.isfile(c):
                return os.path.realpath(c)
        raise IdlError(f"{tok.where()}: error: cannot find included file '{tok.text}' "
                       f"(searched {', '.join(os.path.dirname(c) or '.' for c in cands)})")

    # token helpers -----------------------------------------------------------------------------
    def peek(self, k: int = 0) -> Tok:
        return self.toks[min(self.pos + k, len(self.toks) - 1)]

    def next(self) -> Tok:
        t = self.toks[self.pos]
        if t.kind != "eof":
            self.pos += 1
        return t

    def is_(self, text: str, k: int = 0) -> bool:
        t = self.peek(k)
        return t.kind in ("punct", "id") and t.text == text

    def expect(self, text: str, what: str) -> Tok:
        t = self.next()
        if t.kind in ("punct", "id") and t.text == text:
            return t
        raise IdlError(f"{t.where()}: error: expected '{text}' {what}, got '{t.text}'")

    def ident(self, what: str) -> Tok:
        t = self.next()
        if t.kind != "id":
            raise IdlError(f"{t.where()}: error: expected an identifier for {what}, got '{t.text}'")
        if t.text in IDL_KEYWORDS:
            raise IdlError(f"{t.where()}: error: '{t.text}' is an IDL keyword and cannot name {what}")
        if t.text in CPP_KEYWORDS:
            raise IdlError(f"{t.where()}: error: '{t.text}' is a C++ keyword and cannot name {what}")
        return t

    # grammar -----------------------------------------------------------------------------------
    def _definitions(self, idl: IdlFile, scope: list[str], top: bool) -> None:
        while True:
            t = self.peek()
            if t.kind == "eof":
                if not top:
                    raise IdlError(f"{t.where()}: error: expected '}}' to close module "
                                   f"'{'::'.join(scope)}', got end of file")
                return
            if not top and self.is_("}"):
                return
            if t.kind == "include":
                self.next()
                if not top or scope:
                    raise IdlError(f"{t.where()}: error: #include is only allowed at file scope")
                path = self._resolve_include(t, idl.path)
                self.parse_file(path)
                idl.includes.append(path)
                continue
            self._definition(idl, scope)

    def _annotations(self) -> tuple[list[tuple[str, Tok]], bool]:
        anns, topic = [], False
        while True:
            t = self.peek()
            if t.kind == "topic":
                self.next()
                topic = True
                continue
            if not self.is_("@"):
                return anns, topic
            self.next()
            name = self.next()
            if name.kind != "id":
                raise IdlError(f"{name.where()}: error: expected an annotation name after '@', got '{name.text}'")
            ann = name.text
            if self.is_("("):
                self.next()
                args = []
                while not self.is_(")"):
                    a = self.next()
                    if a.kind == "eof":
                        raise IdlError(f"{a.where()}: error: expected ')' to close @{ann}(")
                    args.append(a.text)
                self.next()
                if ann == "extensibility" and len(args) == 1:
                    ann = args[0].lower()
                elif ann == "key" and args in (["TRUE"], ["true"]):
                    pass
                else:
                    raise IdlError(f"{name.where()}: error: unsupported annotation @{ann}({' '.join(args)})")
            anns.append((ann, name))

    def _definition(self, idl: IdlFile, scope: list[str]) -> None:
        anns, topic = self._annotations()
        t = self.peek()
        if topic and not self.is_("struct"):
            raise IdlError(f"{t.where()}: error: '// @hrc:topic' must directly precede a struct, got '{t.text}'")
        if self.is_("module"):
            self._no_annotations(anns, "a module")
            self.next()
            name = self.ident("a module")
            self.expect("{", f"after 'module {name.text}'")
            self.modules.add("::".join(scope + [name.text]))
            self._definitions(idl, scope + [name.text], top=False)
            self.expect("}", f"to close module '{name.text}'")
            self.expect(";", f"after the closing '}}' of module '{name.text}'")
        elif self.is_("struct"):
            self._struct(idl, scope, anns, topic)
        elif self.is_("enum"):
            self._no_annotations(anns, "an enum")
            self._enum(idl, scope)
        elif self.is_("const"):
            self._no_annotations(anns, "a const")
            self._const(idl, scope)
        elif t.kind == "id" and t.text in ("union", "typedef", "interface", "valuetype", "bitmask", "bitset"):
            raise IdlError(f"{t.where()}: error: '{t.text}' is not supported by hrc_idlgen "
                           f"(supported: module, struct, enum, const)")
        else:
            raise IdlError(f"{t.where()}: error: expected 'module', 'struct', 'enum' or 'const', got '{t.text}'")

    def _no_annotations(self, anns, what: str) -> None:
        if anns:
            ann, tok = anns[0]
            raise IdlError(f"{tok.where()}: error: annotation @{ann} is not supported on {what}")

    def _declare(self, full: str, obj, tok: Tok) -> None:
        if full in self.symbols or full in self.modules:
            raise IdlError(f"{tok.where()}: error: '{full}' is already defined")
        self.symbols[full] = obj

    def _struct(self, idl: IdlFile, scope: list[str], anns, topic: bool) -> None:
        kw = self.next()
        name = self.ident("a struct")
        full = "::".join(scope + [name.text])
        ext = [a for a in anns if a[0] in ("final", "appendable", "mutable")]
        others = [a for a in anns if a[0] not in ("final", "appendable", "mutable")]
        if others:
            raise IdlError(f"{others[0][1].where()}: error: annotation @{others[0][0]} is not supported on a struct")
        if not ext:
            raise IdlError(f"{kw.where()}: error: struct '{full}' must be annotated @final "
                           f"(XCDR1 interop rule, see DDS-INTEROP.md §1)")
        if ext[0][0] != "final" or len(ext) > 1:
            bad = [a for a in ext if a[0] != "final"][0] if ext[0][0] == "final" else ext[0]
            raise IdlError(f"{bad[1].where()}: error: struct '{full}' is @{bad[0]}; only @final is allowed "
                           f"(Fast DDS 2.9 can only do XCDR1, see DDS-INTEROP.md §1.2)")
        if self.is_(":"):
            raise IdlError(f"{self.peek().where()}: error: struct inheritance is not supported ('{full}')")
        self.expect("{", f"after 'struct {name.text}'")
        members: list[Member] = []
        seen: set[str] = set()
        while not self.is_("}"):
            if self.peek().kind == "eof":
                raise IdlError(f"{self.peek().where()}: error: expected '}}' to close struct '{full}'")
            members.extend(self._member(scope, full, seen))
        self.next()
        self.expect(";", f"after the closing '}}' of struct '{full}'")
        if not members:
            raise IdlError(f"{name.where()}: error: struct '{full}' has no members")
        s = StructDef(name.text, scope, members, topic, idl.path, name.line)
        self._declare(full, s, name)
        self._check_key(s)
        idl.items.append(s)

    def _member(self, scope: list[str], owner: str, seen: set[str]) -> list[Member]:
        anns, topic = self._annotations()
        if topic:
            raise IdlError(f"{self.peek().where()}: error: '// @hrc:topic' must precede a struct, not a member")
        key = False
        for ann, tok in anns:
            if ann == "key":
                key = True
            else:
                raise IdlError(f"{tok.where()}: error: annotation @{ann} is not supported on a member")
        typ = self._type(scope)
        out = []
        while True:
            name = self.ident(f"a member of '{owner}'")
            if name.text in seen:
                raise IdlError(f"{name.where()}: error: member '{name.text}' is already declared in '{owner}'")
            seen.add(name.text)
            dims = []
            while self.is_("["):
                self.next()
                dims.append(self._const_expr(scope, "an array dimension", literal_only=True))
                self.expect("]", "to close the array dimension")
            mtype = Arr(typ, dims) if dims else typ
            out.append(Member(name.text, mtype, key, name))
            if self.is_(","):
                self.next()
                continue
            self.expect(";", f"after member '{name.text}' of '{owner}'")
            return out

    def _type(self, scope: list[str]):
        t = self.peek()
        if t.kind != "id" and not self.is_("::"):
            raise IdlError(f"{t.where()}: error: expected a type, got '{t.text}'")
        if t.text == "unsigned":
            self.next()
            if self.is_("short"):
                self.next()
                return Prim("unsigned short")
            if self.is_("long"):
                self.next()
                if self.is_("long"):
                    self.next()
                    return Prim("unsigned long long")
                return Prim("unsigned long")
            raise IdlError(f"{self.peek().where()}: error: expected 'short' or 'long' after 'unsigned', "
                           f"got '{self.peek().text}'")
        if t.text == "long":
            self.next()
            if self.is_("long"):
                self.next()
                return Prim("long long")
            if self.is_("double"):
                raise IdlError(f"{t.where()}: error: 'long double' is not supported")
            return Prim("long")
        if t.text in ("boolean", "char", "octet", "short", "float", "double"):
            self.next()
            return Prim(t.text)
        if t.text in ("uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64"):
            self.next()
            return Prim({"uint8": "octet", "int16": "short", "uint16": "unsigned short",
                         "int32": "long", "uint32": "unsigned long", "int64": "long long",
                         "uint64": "unsigned long long"}[t.text])
        if t.text == "int8":
            self._unsupported(t, "int8 (use octet or short)")
        if t.text == "string":
            self.next()
            bound = None
            if self.is_("<"):
                self.next()
                bound = self._const_expr(scope, "a string bound", literal_only=True)
                self.expect(">", "to close string<")
            return Str(bound)
        if t.text == "sequence":
            self.next()
            self.expect("<", "after 'sequence'")
            elem = self._type(scope)
            bound = None
            if self.is_(","):
                self.next()
                bound = self._const_expr(scope, "a sequence bound")
            self.expect(">", "to close sequence<")
            return Seq(elem, bound)
        if t.text in ("wstring", "wchar", "any", "fixed", "long double"):
            self._unsupported(t, f"'{t.text}'")
        name, tok = self._scoped_name()
        obj = self._lookup(name, scope, tok)
        if isinstance(obj, ConstDef):
            raise IdlError(f"{tok.where()}: error: '{name}' is a constant, not a type")
        return obj

    def _unsupported(self, t: Tok, what: str):
        raise IdlError(f"{t.where()}: error: type {what} is not supported by hrc_idlgen")

    def _scoped_name(self) -> tuple[str, Tok]:
        first = self.peek()
        parts = []
        if self.is_("::"):
            self.next()
            parts.append("")
        while True:
            t = self.next()
            if t.kind != "id":
                raise IdlError(f"{t.where()}: error: expected a type name, got '{t.text}'")
            parts.append(t.text)
            if self.is_("::"):
                self.next()
                continue
            return "::".join(parts), first

    def _lookup(self, name: str, scope: list[str], tok: Tok):
        if name.startswith("::"):
            cands = [name[2:]]
        else:
            cands = ["::".join(scope[:i] + [name]) for i in range(len(scope), -1, -1)]
        for c in cands:
            if c in self.symbols:
                return self.symbols[c]
        raise IdlError(f"{tok.where()}: error: unknown type '{name}' (not a primitive, and no struct, enum or "
                       f"const of that name is visible from '{'::'.join(scope) or '<global>'}'; "
                       f"missing #include?)")

    def _const_expr(self, scope: list[str], what: str, literal_only: bool = False) -> int:
        t = self.peek()
        if literal_only and t.kind != "int":
            raise IdlError(f"{t.where()}: error: {what} must be an integer literal, got '{t.text}' (fastddsgen "
                           f"2.3.0 emits uncompilable C++ for named constants there; constants are fine in "
                           f"sequence bounds)")
        if t.kind == "int":
            self.next()
            v = int(t.text, 0)
        elif t.kind == "id" or self.is_("::"):
            name, tok = self._scoped_name()
            obj = self._lookup(name, scope, tok)
            if not isinstance(obj, ConstDef):
                raise IdlError(f"{tok.where()}: error: '{name}' is not an integer constant ({what})")
            v = obj.value
        else:
            raise IdlError(f"{t.where()}: error: expected an integer or a constant name for {what}, "
                           f"got '{t.text}'")
        if self.is_("*"):
            self.next()
            v *= self._const_expr(scope, what)
        if v <= 0:
            raise IdlError(f"{t.where()}: error: {what} must be positive, got {v}")
        return v

    def _enum(self, idl: IdlFile, scope: list[str]) -> None:
        self.next()
        name = self.ident("an enum")
        self.expect("{", f"after 'enum {name.text}'")
        enumerators = []
        while True:
            e = self.ident(f"an enumerator of '{name.text}'")
            if e.text in enumerators:
                raise IdlError(f"{e.where()}: error: enumerator '{e.text}' repeated in enum '{name.text}'")
            if self.is_("@") or self.is_("="):
                raise IdlError(f"{self.peek().where()}: error: explicit enumerator values are not supported")
            enumerators.append(e.text)
            if self.is_(","):
                self.next()
                if self.is_("}"):
                    break
                continue
            break
        self.expect("}", f"to close enum '{name.text}'")
        self.expect(";", f"after the closing '}}' of enum '{name.text}'")
        en = EnumDef(name.text, scope, enumerators, idl.path, name.line)
        self._declare(en.full, en, name)
        # IDL (and idlc's C output) put enumerators in the enclosing scope: they must be unique there.
        for e in enumerators:
            full = "::".join(scope + [e])
            if full in self.symbols or full in self.enumerators:
                raise IdlError(f"{name.where()}: error: enumerator '{e}' of enum '{en.full}' clashes with "
                               f"'{full}' already defined in the same module (prefix enumerators, e.g. "
                               f"{name.text.upper()}_{e})")
            self.enumerators[full] = en
        idl.items.append(en)

    def _const(self, idl: IdlFile, scope: list[str]) -> None:
        kw = self.next()
        typ = self._type(scope)
        if not isinstance(typ, Prim) or typ.name in ("boolean", "char", "float", "double"):
            raise IdlError(f"{kw.where()}: error: only integer constants are supported")
        name = self.ident("a constant")
        self.expect("=", f"after 'const ... {name.text}'")
        v = self._const_expr(scope, f"constant '{name.text}'")
        self.expect(";", f"after constant '{name.text}'")
        c = ConstDef(name.text, scope, typ.cpp, v)
        self._declare("::".join(scope + [name.text]), c, name)
        idl.items.append(c)

    # rules -------------------------------------------------------------------------------------
    def _check_key(self, s: StructDef) -> None:
        size = 0
        for m in s.members:
            if not m.key:
                continue
            if not is_fixed_key_type(m.type):
                raise IdlError(f"{m.tok.where()}: error: key member '{s.full}::{m.name}' has type "
                               f"{describe(m.type)}; a key must be fixed-size (primitives, enums, arrays of "
                               f"those; no strings or sequences), see DDS-INTEROP.md §1.4")
            size = key_append(size, m.type)
        if size > 16:
            raise IdlError(f"{s.file}:{s.line}: error: key of struct '{s.full}' is {size} bytes of XCDR1; "
                           f"cross-vendor keys must be at most 16 bytes (DDS-INTEROP.md §1.4)")


def describe(t) -> str:
    if isinstance(t, Prim):
        return t.name
    if isinstance(t, Str):
        return "string" + (f"<{t.bound}>" if t.bound else "")
    if isinstance(t, Seq):
        return f"sequence<{describe(t.elem)}{', ' + str(t.bound) if t.bound else ''}>"
    if isinstance(t, Arr):
        return describe(t.elem) + "".join(f"[{d}]" for d in t.dims)
    if isinstance(t, EnumDef):
        return f"enum {t.full}"
    return f"struct {t.full}"


def is_fixed_key_type(t) -> bool:
    if isinstance(t, Arr):
        return is_fixed_key_type(t.elem)
    return isinstance(t, (Prim, EnumDef))


def prim_size(t) -> int:
    return 4 if isinstance(t, EnumDef) else t.size


def key_append(offset: int, t) -> int:
    """Returns the offset after appending key member type t at offset (XCDR1 alignment)."""
    count = 1
    while isinstance(t, Arr):
        for d in t.dims:
            count *= d
        t = t.elem
    sz = prim_size(t)
    offset = (offset + sz - 1) // sz * sz
    return offset + sz * count


# --------------------------------------------------------------------------------------------- C++ emit
def cpp_name(obj) -> str:
    return "::" + obj.full


def cpp_type(t) -> str:
    if isinstance(t, Prim):
        return t.cpp
    if isinstance(t, Str):
        return "std::string"
    if isinstance(t, Seq):
        return f"std::vector<{cpp_type(t.elem)}>"
    if isinstance(t, Arr):
        inner = cpp_type(t.elem)
        for d in reversed(t.dims):
            inner = f"std::array<{inner}, {d}>"
        return inner
    return cpp_name(t)


def default_init(t) -> str:
    if isinstance(t, EnumDef):
        return f"{{{cpp_name(t)}::{t.enumerators[0]}}}"
    return "{}"


def min_wire_size(t) -> int:
    """Lower bound of the bytes an element of type t occupies on the wire (for length sanity checks)."""
    if isinstance(t, Prim):
        return t.size
    if isinstance(t, (EnumDef, Str, Seq)):
        return 4
    if isinstance(t, Arr):
        n = 1
        for d in t.dims:
            n *= d
        return n * min_wire_size(t.elem)
    return max(1, sum(min_wire_size(m.type) for m in t.members))


class Emitter:
    def __init__(self):
        self.lines: list[str] = []
        self.var = 0

    def fresh(self) -> str:
        self.var += 1
        return f"i{self.var}"


def ser_stmts(t, expr: str, path: str, out: list[str], ind: str, em: Emitter, key_writer: str = "w") -> None:
    w = key_writer
    if isinstance(t, Prim):
        out.append(f"{ind}{w}.write(static_cast<{t.cpp}>({expr}));" if t.name == "boolean"
                   else f"{ind}{w}.write({expr});")
    elif isinstance(t, EnumDef):
        out.append(f"{ind}{w}.write_enum({expr});")
    elif isinstance(t, Str):
        if t.bound:
            out.append(f"{ind}if ({expr}.size() > {t.bound}) idlgen_detail::bound_error({path}, {expr}.size(), {t.bound});")
        out.append(f"{ind}{w}.write_string({expr});")
    elif isinstance(t, Seq):
        if t.bound:
            out.append(f"{ind}if ({expr}.size() > {t.bound}) idlgen_detail::bound_error({path}, {expr}.size(), {t.bound});")
        else:
            out.append(f"{ind}if ({expr}.size() > 0xFFFFFFFFu) idlgen_detail::bound_error({path}, {expr}.size(), 0xFFFFFFFFu);")
        out.append(f"{ind}{w}.write_length(static_cast<std::uint32_t>({expr}.size()));")
        if isinstance(t.elem, Prim) and t.elem.name == "octet":
            out.append(f"{ind}{w}.write_bytes({expr}.data(), {expr}.size());")
        else:
            v = em.fresh()
            out.append(f"{ind}for (const auto& {v} : {expr}) {{")
            ser_stmts(t.elem, v, path, out, ind + "  ", em, w)
            out.append(f"{ind}}}")
    elif isinstance(t, Arr):
        inner = Arr(t.elem, t.dims[1:]) if len(t.dims) > 1 else t.elem
        if isinstance(inner, Prim) and inner.name == "octet":
            out.append(f"{ind}{w}.write_bytes({expr}.data(), {expr}.size());")
        else:
            v = em.fresh()
            out.append(f"{ind}for (const auto& {v} : {expr}) {{")
            ser_stmts(inner, v, path, out, ind + "  ", em, w)
            out.append(f"{ind}}}")
    else:
        out.append(f"{ind}::hrc::comm::TypeSupport<{cpp_name(t)}>::serialize({expr}, {w});")


def de_stmts(t, expr: str, path: str, out: list[str], ind: str, em: Emitter) -> None:
    if isinstance(t, Prim):
        out.append(f"{ind}r.read({expr});")
    elif isinstance(t, EnumDef):
        v = em.fresh()
        out.append(f"{ind}{{ const std::uint32_t {v} = r.read_enum_value();")
        out.append(f"{ind}  if ({v} >= {len(t.enumerators)}u) r.fail({path}, \"unknown enumerator \" + "
                   f"std::to_string({v}) + \" of {t.full}\", r.position() - 4);")
        out.append(f"{ind}  {expr} = static_cast<{cpp_name(t)}>({v}); }}")
    elif isinstance(t, Str):
        out.append(f"{ind}r.read_string({expr});")
        if t.bound:
            out.append(f"{ind}if ({expr}.size() > {t.bound}) r.fail({path}, idlgen_detail::bound_message({expr}.size(), "
                       f"{t.bound}));")
    elif isinstance(t, Seq):
        n = em.fresh()
        out.append(f"{ind}{{ const std::uint32_t {n} = r.read_length({min_wire_size(t.elem)});")
        if t.bound:
            out.append(f"{ind}  if ({n} > {t.bound}u) r.fail({path}, idlgen_detail::bound_message({n}, {t.bound}), "
                       f"r.position() - 4);")
        if isinstance(t.elem, Prim) and t.elem.name == "octet":
            out.append(f"{ind}  {expr}.resize({n});")
            out.append(f"{ind}  r.read_bytes({expr}.data(), {n});")
        elif isinstance(t.elem, Prim) and t.elem.name == "boolean":
            out.append(f"{ind}  {expr}.assign({n}, false);")
            v = em.fresh()
            out.append(f"{ind}  for (std::uint32_t {v} = 0; {v} < {n}; ++{v}) {{ bool b = false; r.read(b); "
                       f"{expr}[{v}] = b; }}")
        else:
            out.append(f"{ind}  {expr}.resize({n});")
            v = em.fresh()
            out.append(f"{ind}  for (auto& {v} : {expr}) {{")
            de_stmts(t.elem, v, path, out, ind + "    ", em)
            out.append(f"{ind}  }}")
        out.append(f"{ind}}}")
    elif isinstance(t, Arr):
        inner = Arr(t.elem, t.dims[1:]) if len(t.dims) > 1 else t.elem
        if isinstance(inner, Prim) and inner.name == "octet":
            out.append(f"{ind}r.read_bytes({expr}.data(), {expr}.size());")
        else:
            v = em.fresh()
            out.append(f"{ind}for (auto& {v} : {expr}) {{")
            de_stmts(inner, v, path, out, ind + "  ", em)
            out.append(f"{ind}}}")
    else:
        out.append(f"{ind}::hrc::comm::TypeSupport<{cpp_name(t)}>::deserialize({expr}, r);")


def needs_validation(t) -> bool:
    if isinstance(t, (Str, Seq)):
        return bool(t.bound) or (isinstance(t, Seq) and needs_validation(t.elem))
    if isinstance(t, Arr):
        return needs_validation(t.elem)
    if isinstance(t, EnumDef):
        return True
    if isinstance(t, StructDef):
        return any(needs_validation(m.type) for m in t.members)
    return False


def val_stmts(t, expr: str, path_expr: str, out: list[str], ind: str, em: Emitter) -> None:
    """path_expr: C++ expression yielding std::string path of this element."""
    if isinstance(t, EnumDef):
        out.append(f"{ind}if (static_cast<std::uint32_t>({expr}) >= {len(t.enumerators)}u) "
                   f"return {path_expr} + \": unknown enumerator \" + "
                   f"std::to_string(static_cast<std::uint32_t>({expr}));")
    elif isinstance(t, Str):
        if t.bound:
            out.append(f"{ind}if ({expr}.size() > {t.bound}) return {path_expr} + "
                       f"\": \" + idlgen_detail::bound_message({expr}.size(), {t.bound});")
    elif isinstance(t, Seq):
        if t.bound:
            out.append(f"{ind}if ({expr}.size() > {t.bound}) return {path_expr} + "
                       f"\": \" + idlgen_detail::bound_message({expr}.size(), {t.bound});")
        if needs_validation(t.elem):
            v = em.fresh()
            out.append(f"{ind}for (std::size_t {v} = 0; {v} < {expr}.size(); ++{v}) {{")
            val_stmts(t.elem, f"{expr}[{v}]", f"{path_expr} + \"[\" + std::to_string({v}) + \"]\"", out,
                      ind + "  ", em)
            out.append(f"{ind}}}")
    elif isinstance(t, Arr):
        if needs_validation(t.elem):
            inner = Arr(t.elem, t.dims[1:]) if len(t.dims) > 1 else t.elem
            v = em.fresh()
            out.append(f"{ind}for (std::size_t {v} = 0; {v} < {expr}.size(); ++{v}) {{")
            val_stmts(inner, f"{expr}[{v}]", f"{path_expr} + \"[\" + std::to_string({v}) + \"]\"", out,
                      ind + "  ", em)
            out.append(f"{ind}}}")
    elif isinstance(t, StructDef):
        if needs_validation(t):
            v = em.fresh()
            out.append(f"{ind}if (auto {v} = ::hrc::comm::TypeSupport<{cpp_name(t)}>::validate({expr})) "
                       f"return {path_expr} + \".\" + *{v};")


def cstr(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def dds_type_name(s: StructDef) -> str:
    return "::".join(s.scope + ["dds_", s.name + "_"])


def guard_for(base: str, suffix: str) -> str:
    return "HRC_IDL_" + re.sub(r"\W", "_", base).upper() + "_" + suffix


HEADER_BANNER = "// Generated by tools/idlgen/hrc_idlgen.py from {src}. Do not edit.\n"


def open_ns(scope: list[str]) -> str:
    return f"namespace {'::'.join(scope)} {{" if scope else ""


def close_ns(scope: list[str]) -> str:
    return f"}}  // namespace {'::'.join(scope)}" if scope else ""


def emit_header(idl: IdlFile, base: str, stem_of) -> str:
    L = [HEADER_BANNER.format(src=os.path.basename(idl.path)), "#pragma once", "",
         "#include <array>", "#include <cstddef>", "#include <cstdint>", "#include <optional>",
         "#include <string>", "#include <string_view>", "#include <vector>", "",
         '#include "hrc/comm/type_support.hpp"']
    for inc in idl.includes:
        L.append(f'#include "hrc_idl/{stem_of(inc)}.hpp"')
    L.append("")
    for item in idl.items:
        L.append(open_ns(item.scope))
        if isinstance(item, ConstDef):
            L.append(f"inline constexpr {item.cpp_type} {item.name} = {item.value};")
        elif isinstance(item, EnumDef):
            L.append(f"/// IDL enum {item.full} (uint32 on the wire).")
            L.append(f"enum class {item.name} : std::uint32_t {{ {', '.join(item.enumerators)} }};")
            L.append(f"/// Enumerator name, or \"<invalid>\" for a value outside the enum.")
            L.append(f"constexpr std::string_view to_string({item.name} v) noexcept {{")
            L.append("  switch (v) {")
            for e in item.enumerators:
                L.append(f"    case {item.name}::{e}: return \"{e}\";")
            L.append("  }")
            L.append('  return "<invalid>";')
            L.append("}")
        else:
            keys = [m.name for m in item.members if m.key]
            doc = f"/// IDL struct {item.full}" + (f" (key: {', '.join(keys)})" if keys else "") + \
                  (" [topic]" if item.topic else "") + "."
            L.append(doc)
            L.append(f"struct {item.name} {{")
            for m in item.members:
                L.append(f"  {cpp_type(m.type)} {m.name}{default_init(m.type)};")
            L.append("")
            L.append(f"  bool operator==(const {item.name}&) const = default;")
            L.append("};")
        L.append(close_ns(item.scope))
        L.append("")
    structs = [i for i in idl.items if isinstance(i, StructDef)]
    if structs:
        L.append("namespace hrc::comm {")
        for s in structs:
            size = 0
            for m in s.members:
                if m.key:
                    size = key_append(size, m.type)
            L.append(f"template <>\nstruct TypeSupport<{cpp_name(s)}> {{")
            L.append(f"  using Type = {cpp_name(s)};")
            L.append(f"  static constexpr std::string_view dds_type_name = {cstr(dds_type_name(s))};")
            L.append(f"  static constexpr std::string_view idl_name = {cstr(s.full)};")
            L.append(f"  static constexpr bool keyed = {'true' if s.keyed else 'false'};")
            L.append(f"  static constexpr std::size_t max_key_size = {size};")
            L.append("  static void serialize(const Type& v, cdr::Writer& w);")
            L.append("  static void deserialize(Type& v, cdr::Reader& r);")
            L.append("  static void serialize_key(const Type& v, cdr::Writer& w);")
            L.append("  static std::optional<std::string> validate(const Type& v);")
            L.append("};")
        L.append("}  // namespace hrc::comm")
    return "\n".join(L) + "\n"


def emit_source(idl: IdlFile, stem: str) -> str:
    L = [HEADER_BANNER.format(src=os.path.basename(idl.path)), f'#include "hrc_idl/{stem}.hpp"', "",
         "#include <string>", "", "namespace hrc::comm {", "namespace {", "namespace idlgen_detail {",
         "[[maybe_unused]] std::string bound_message(std::size_t n, std::size_t bound) {",
         '  return "length " + std::to_string(n) + " exceeds bound " + std::to_string(bound);', "}",
         "[[maybe_unused]] [[noreturn]] void bound_error(std::string_view path, std::size_t n, std::size_t bound) {",
         '  throw cdr::Error("cdr: " + std::string(path) + ": " + bound_message(n, bound));', "}",
         "}  // namespace idlgen_detail", "}  // namespace", ""]
    for s in (i for i in idl.items if isinstance(i, StructDef)):
        T = f"TypeSupport<{cpp_name(s)}>"
        em = Emitter()
        L.append(f"void {T}::serialize(const Type& v, cdr::Writer& w) {{")
        for m in s.members:
            ser_stmts(m.type, f"v.{m.name}", cstr(f"{s.full}.{m.name}"), L, "  ", em)
        L.append("}")
        L.append("")
        L.append(f"void {T}::deserialize(Type& v, cdr::Reader& r) {{")
        for m in s.members:
            de_stmts(m.type, f"v.{m.name}", cstr(f"{s.full}.{m.name}"), L, "  ", em)
        L.append("}")
        L.append("")
        keys = [m for m in s.members if m.key]
        L.append(f"void {T}::serialize_key([[maybe_unused]] const Type& v, [[maybe_unused]] cdr::Writer& w) {{")
        for m in keys:
            ser_stmts(m.type, f"v.{m.name}", cstr(f"{s.full}.{m.name}"), L, "  ", em)
        L.append("}")
        L.append("")
        L.append(f"std::optional<std::string> {T}::validate([[maybe_unused]] const Type& v) {{")
        for m in s.members:
            val_stmts(m.type, f"v.{m.name}", f"std::string({cstr(m.name)})", L, "  ", em)
        L.append("  return std::nullopt;")
        L.append("}")
        L.append("")
    L.append("}  // namespace hrc::comm")
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------------------------- samples
SAMPLES_BASE = r"""// Generated by tools/idlgen/hrc_idlgen.py. Do not edit.
// Deterministic sample values for tests and benchmarks (see docs/idl.md).
#ifndef HRC_IDL_SAMPLES_BASE_HPP
#define HRC_IDL_SAMPLES_BASE_HPP

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

namespace hrc::idl::testing {

/// Empty: zeros, empty strings and sequences. Typical: deterministic non-trivial values, varied per field.
/// MaxBound: bounded strings/sequences at their bound (unbounded: 256 chars / 1000 elements), multi-byte
/// UTF-8, extreme integers and doubles (max, lowest, denorm_min, -0.0; never NaN).
enum class SampleShape { Empty, Typical, MaxBound };

/// Specialised by the generated X_samples.hpp for every IDL struct.
template <class T>
T make_sample(SampleShape shape);

namespace detail {

/// Exactly `bytes` bytes of valid UTF-8 with multi-byte characters (ASCII pad at the end if needed).
inline std::string utf8_fill(std::size_t bytes) {
  static const char* const kChars[] = {"G", "r", "\xC3\xBC", "\xC3\x9F", "e", " ", "\xE2\x9C\x93", " ",
                                       "\xE6\x9D\xB1", "\xE4\xBA\xAC", " "};
  std::string s;
  for (std::size_t k = 0;; ++k) {
    const std::string c = kChars[k % (sizeof(kChars) / sizeof(kChars[0]))];
    if (s.size() + c.size() > bytes) break;
    s += c;
  }
  while (s.size() < bytes) s += '.';
  return s;
}

inline std::string string_value(SampleShape shape, int k, std::size_t i, std::size_t bound, const char* name) {
  switch (shape) {
    case SampleShape::Empty: return {};
    case SampleShape::Typical: {
      std::string s = std::string(name) + "-" + std::to_string(k) + (i ? "." + std::to_string(i) : "");
      if (bound != 0 && s.size() > bound) s.resize(bound);
      return s;
    }
    case SampleShape::MaxBound: return utf8_fill(bound != 0 ? bound : 256);
  }
  return {};
}

template <class T>
T value(SampleShape shape, int k, std::size_t i) {
  const std::size_t j = static_cast<std::size_t>(k) + i;
  if (shape == SampleShape::Empty) return T{};
  if constexpr (std::is_same_v<T, bool>) {
    return shape == SampleShape::MaxBound ? true : (j % 2 == 0);
  } else if constexpr (std::is_same_v<T, char>) {
    return shape == SampleShape::MaxBound ? '~' : static_cast<char>('a' + j % 26);
  } else if constexpr (std::is_integral_v<T>) {
    if (shape == SampleShape::MaxBound)
      return (j % 2 == 0) ? std::numeric_limits<T>::max() : std::numeric_limits<T>::min();
    long long v = static_cast<long long>((j * 7 + 3) % 100 + 1);
    if constexpr (std::is_signed_v<T>) {
      if (j % 2 == 1) v = -v;
    }
    return static_cast<T>(v);
  } else {
    if (shape == SampleShape::MaxBound) {
      switch (j % 4) {
        case 0: return std::numeric_limits<T>::max();
        case 1: return std::numeric_limits<T>::lowest();
        case 2: return std::numeric_limits<T>::denorm_min();
        default: return static_cast<T>(-0.0);
      }
    }
    const T v = static_cast<T>(0.5 + 1.25 * static_cast<double>(j % 97));
    return (j % 2 == 1) ? -v : v;
  }
}

template <class E>
E enum_value(SampleShape shape, int k, std::size_t i, std::uint32_t count) {
  switch (shape) {
    case SampleShape::Empty: return static_cast<E>(0);
    case SampleShape::Typical: return static_cast<E>((static_cast<std::size_t>(k) + 1 + i) % count);
    case SampleShape::MaxBound: return static_cast<E>(count - 1);
  }
  return static_cast<E>(0);
}

inline std::size_t seq_count(SampleShape shape, std::size_t bound) {
  switch (shape) {
    case SampleShape::Empty: return 0;
    case SampleShape::Typical: return bound != 0 && bound < 3 ? bound : 3;
    case SampleShape::MaxBound: return bound != 0 ? bound : 1000;
  }
  return 0;
}

}  // namespace detail
}  // namespace hrc::idl::testing

#endif  // HRC_IDL_SAMPLES_BASE_HPP
"""


def sample_stmts(t, target: str, k: int, idx: str, name: str, out: list[str], ind: str, em: Emitter) -> None:
    """Assign a sample value of type t to target; idx is a C++ expression of the element index."""
    if isinstance(t, Prim):
        out.append(f"{ind}{target} = detail::value<{t.cpp}>(shape, {k}, {idx});")
    elif isinstance(t, EnumDef):
        out.append(f"{ind}{target} = detail::enum_value<{cpp_name(t)}>(shape, {k}, {idx}, "
                   f"{len(t.enumerators)});")
    elif isinstance(t, Str):
        out.append(f"{ind}{target} = detail::string_value(shape, {k}, {idx}, {t.bound or 0}, {cstr(name)});")
    elif isinstance(t, StructDef):
        out.append(f"{ind}{target} = make_sample<{cpp_name(t)}>(shape);")
    elif isinstance(t, Seq):
        v = em.fresh()
        out.append(f"{ind}{target}.resize(detail::seq_count(shape, {t.bound or 0}));")
        out.append(f"{ind}for (std::size_t {v} = 0; {v} < {target}.size(); ++{v}) {{")
        if isinstance(t.elem, Prim) and t.elem.name == "boolean":
            out.append(f"{ind}  {target}[{v}] = detail::value<bool>(shape, {k}, {v});")
        else:
            sample_stmts(t.elem, f"{target}[{v}]", k, v, name, out, ind + "  ", em)
        out.append(f"{ind}}}")
    elif isinstance(t, Arr):
        inner = Arr(t.elem, t.dims[1:]) if len(t.dims) > 1 else t.elem
        v = em.fresh()
        out.append(f"{ind}for (std::size_t {v} = 0; {v} < {target}.size(); ++{v}) {{")
        sample_stmts(inner, f"{target}[{v}]", k, f"{idx} + {v}" if idx != "0" else v, name, out, ind + "  ", em)
        out.append(f"{ind}}}")


def emit_samples_header(idl: IdlFile, stem: str) -> str:
    L = [HEADER_BANNER.format(src=os.path.basename(idl.path)), "#pragma once", "",
         '#include "hrc_idl/samples.hpp"', f'#include "hrc_idl/{stem}.hpp"', "",
         "namespace hrc::idl::testing {"]
    for s in (i for i in idl.items if isinstance(i, StructDef)):
        L.append(f"template <>\n{cpp_name(s)} make_sample<{cpp_name(s)}>(SampleShape shape);")
    L.append("}  // namespace hrc::idl::testing")
    return "\n".join(L) + "\n"


def emit_samples_source(idl: IdlFile, stem: str, stem_of) -> str:
    L = [HEADER_BANNER.format(src=os.path.basename(idl.path)), f'#include "hrc_idl/{stem}_samples.hpp"']
    for inc in idl.includes:
        L.append(f'#include "hrc_idl/{stem_of(inc)}_samples.hpp"')
    L += ["", "namespace hrc::idl::testing {"]
    for s in (i for i in idl.items if isinstance(i, StructDef)):
        em = Emitter()
        L.append(f"template <>\n{cpp_name(s)} make_sample<{cpp_name(s)}>(SampleShape shape) {{")
        L.append(f"  {cpp_name(s)} v{{}};")
        for k, m in enumerate(s.members):
            sample_stmts(m.type, f"v.{m.name}", k, "0", m.name, L, "  ", em)
        L.append("  return v;")
        L.append("}")
        L.append("")
    L.append("}  // namespace hrc::idl::testing")
    return "\n".join(L) + "\n"


def emit_type_list(files: list[IdlFile]) -> str:
    """Dependency-free X-macro lists with the pieces of each name, for code that must not include our types
    (e.g. a TU that includes vendor-generated classes of the same C++ names)."""
    structs = [i for f in files for i in f.items if isinstance(i, StructDef)]

    def ex(s: StructDef) -> str:
        return f"X({cpp_name(s)}, {'::'.join(s.scope) or '::'}, {s.name}, {'_'.join(s.scope + [s.name])})"

    L = ["// Generated by tools/idlgen/hrc_idlgen.py. Do not edit.", "#pragma once", "",
         "/// X(cpp_type, cpp_namespace, name, c_name) for every IDL struct; c_name is idlc's C type name",
         "/// (e.g. X(::hrc_robot::msg::JointState, hrc_robot::msg, JointState, hrc_robot_msg_JointState)).",
         "#define HRC_IDL_FOR_EACH_TYPE_EX(X) " + " ".join(ex(s) for s in structs),
         "/// The same for the structs marked '// @hrc:topic'.",
         "#define HRC_IDL_FOR_EACH_TOPIC_TYPE_EX(X) " + " ".join(ex(s) for s in structs if s.topic)]
    return "\n".join(L) + "\n"


def emit_all_types(files: list[IdlFile], stem_of) -> str:
    structs = [i for f in files for i in f.items if isinstance(i, StructDef)]
    L = ["// Generated by tools/idlgen/hrc_idlgen.py. Do not edit.", "#pragma once", ""]
    for f in files:
        L.append(f'#include "hrc_idl/{stem_of(f.path)}.hpp"')
    L.append('#include "hrc_idl/type_list.hpp"')
    L.append("")
    L.append("/// X(type) for every IDL struct (declaration order, files in command-line order).")
    L.append("#define HRC_IDL_FOR_EACH_TYPE(X) " + " ".join(f"X({cpp_name(s)})" for s in structs))
    L.append("/// X(type) for every struct marked '// @hrc:topic' (top-level messages).")
    L.append("#define HRC_IDL_FOR_EACH_TOPIC_TYPE(X) " + " ".join(f"X({cpp_name(s)})" for s in structs if s.topic))
    return "\n".join(L) + "\n"


def emit_all_samples(files: list[IdlFile], stem_of) -> str:
    L = ["// Generated by tools/idlgen/hrc_idlgen.py. Do not edit.", "#pragma once", ""]
    for f in files:
        L.append(f'#include "hrc_idl/{stem_of(f.path)}_samples.hpp"')
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------------------------- json
JSON_BASE = r"""// Generated by tools/idlgen/hrc_idlgen.py. Do not edit.
// Helpers of the generated JSON conversions (X_json.hpp); see docs/idl.md and docs/cli.md.
#ifndef HRC_IDL_JSON_BASE_HPP
#define HRC_IDL_JSON_BASE_HPP

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

namespace hrc::idl::json_detail {

using Json = nlohmann::json;
using JsonError = std::optional<std::string>;

inline std::string field(const std::string& path, std::string_view name) {
  return path.empty() ? std::string(name) : path + "." + std::string(name);
}
inline std::string index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }
inline std::string where(const std::string& path) { return path.empty() ? std::string("(top level)") : path; }

/// JSON kind of a value, for messages ("string \"abc\"", "number 3.5", "object").
inline std::string describe(const Json& j) {
  std::string v = j.is_structured() ? std::string() : " " + j.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (v.size() > 40) v = v.substr(0, 37) + "...";
  return std::string(j.type_name()) + v;
}
inline std::string expected(const std::string& path, std::string_view what, const Json& j) {
  return where(path) + ": expected " + std::string(what) + ", got " + describe(j);
}

template <class T>
constexpr const char* int_name() {
  if constexpr (std::is_same_v<T, std::uint8_t>) return "octet";
  else if constexpr (std::is_same_v<T, std::int16_t>) return "int16";
  else if constexpr (std::is_same_v<T, std::uint16_t>) return "uint16";
  else if constexpr (std::is_same_v<T, std::int32_t>) return "int32";
  else if constexpr (std::is_same_v<T, std::uint32_t>) return "uint32";
  else if constexpr (std::is_same_v<T, std::int64_t>) return "int64";
  else return "uint64";
}

/// Doubles and floats: numbers (shortest round-trip form), non-finite values as "nan", "inf", "-inf".
template <class F>
Json float_to_json(F v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return static_cast<double>(v);
}

/// Any generated type, std::vector, std::array, std::string or primitive.
template <class T>
Json to_json(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v;
  } else if constexpr (std::is_same_v<T, char>) {
    return std::string(1, v);
  } else if constexpr (std::is_integral_v<T>) {
    return v;
  } else if constexpr (std::is_floating_point_v<T>) {
    return float_to_json(v);
  } else if constexpr (std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (requires { v.size(); v.begin(); typename T::value_type; }) {
    Json a = Json::array();
    for (const auto& e : v) {
      if constexpr (std::is_same_v<typename T::value_type, bool>) {
        a.push_back(static_cast<bool>(e));
      } else {
        a.push_back(to_json(e));
      }
    }
    return a;
  } else {
    return to_json_value(v);  // generated struct or enum, found by ADL
  }
}

template <class T>
JsonError prim_from_json(const Json& j, T& out, const std::string& path) {
  if constexpr (std::is_same_v<T, bool>) {
    if (!j.is_boolean()) return expected(path, "boolean", j);
    out = j.get<bool>();
  } else if constexpr (std::is_same_v<T, char>) {
    if (!j.is_string() || j.get_ref<const std::string&>().size() != 1) return expected(path, "char (a 1-byte string)", j);
    out = j.get_ref<const std::string&>()[0];
  } else if constexpr (std::is_integral_v<T>) {
    const std::string what = std::string(int_name<T>()) + " (" + std::to_string(std::numeric_limits<T>::min()) +
                             ".." + std::to_string(std::numeric_limits<T>::max()) + ")";
    if (j.is_number_unsigned()) {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<T>::max())) return expected(path, what, j);
      out = static_cast<T>(u);
    } else if (j.is_number_integer()) {
      const auto s = j.get<std::int64_t>();
      if constexpr (std::is_unsigned_v<T>) {
        if (s < 0 || static_cast<std::uint64_t>(s) > static_cast<std::uint64_t>(std::numeric_limits<T>::max()))
          return expected(path, what, j);
      } else {
        if (s < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
            s > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
          return expected(path, what, j);
      }
      out = static_cast<T>(s);
    } else {
      return expected(path, what, j);
    }
  } else {
    static_assert(std::is_floating_point_v<T>);
    const char* what = std::is_same_v<T, float> ? "float (a number, \"nan\", \"inf\" or \"-inf\")"
                                                : "double (a number, \"nan\", \"inf\" or \"-inf\")";
    if (j.is_string()) {
      const auto& s = j.get_ref<const std::string&>();
      if (s == "nan") out = std::numeric_limits<T>::quiet_NaN();
      else if (s == "inf") out = std::numeric_limits<T>::infinity();
      else if (s == "-inf") out = -std::numeric_limits<T>::infinity();
      else return expected(path, what, j);
    } else if (j.is_number()) {
      const double d = j.get<double>();
      if (std::is_same_v<T, float> && std::isfinite(d) && std::fabs(d) > std::numeric_limits<float>::max())
        return where(path) + ": " + j.dump() + " is out of the range of float";
      out = static_cast<T>(d);
    } else {
      return expected(path, what, j);
    }
  }
  return std::nullopt;
}

inline JsonError string_from_json(const Json& j, std::string& out, const std::string& path, std::size_t bound) {
  if (!j.is_string()) return expected(path, bound ? "string<" + std::to_string(bound) + ">" : "string", j);
  const auto& s = j.get_ref<const std::string&>();
  if (bound && s.size() > bound)
    return where(path) + ": length " + std::to_string(s.size()) + " exceeds bound " + std::to_string(bound);
  out = s;
  return std::nullopt;
}

template <class E, class F>
JsonError seq_from_json(const Json& j, std::vector<E>& out, const std::string& path, std::size_t bound, F&& elem) {
  if (!j.is_array()) return expected(path, bound ? "array (at most " + std::to_string(bound) + " elements)" : "array", j);
  if (bound && j.size() > bound)
    return where(path) + ": length " + std::to_string(j.size()) + " exceeds bound " + std::to_string(bound);
  out.assign(j.size(), E{});
  for (std::size_t i = 0; i < j.size(); ++i) {
    E e{};
    if (auto err = elem(j[i], e, index(path, i))) return err;
    out[i] = std::move(e);
  }
  return std::nullopt;
}

template <class E, std::size_t N, class F>
JsonError array_from_json(const Json& j, std::array<E, N>& out, const std::string& path, F&& elem) {
  if (!j.is_array()) return expected(path, "array of " + std::to_string(N) + " elements", j);
  if (j.size() != N)
    return where(path) + ": expected array of " + std::to_string(N) + " elements, got " + std::to_string(j.size());
  for (std::size_t i = 0; i < N; ++i) {
    if (auto err = elem(j[i], out[i], index(path, i))) return err;
  }
  return std::nullopt;
}

inline std::string unknown_field(const std::string& path, const std::string& key, std::string_view type,
                                 std::string_view fields) {
  return field(path, key) + ": unknown field of " + std::string(type) + " (fields: " + std::string(fields) + ")";
}

}  // namespace hrc::idl::json_detail

#endif  // HRC_IDL_JSON_BASE_HPP
"""


def json_from_expr(t, j: str, target: str, path: str, depth: int = 0) -> str:
    """C++ expression (a JsonError) that parses JSON j into target, with path a std::string expression."""
    if isinstance(t, Prim):
        return f"::hrc::idl::json_detail::prim_from_json({j}, {target}, {path})"
    if isinstance(t, Str):
        return f"::hrc::idl::json_detail::string_from_json({j}, {target}, {path}, {t.bound or 0})"
    if isinstance(t, (EnumDef, StructDef)):
        return f"::{'::'.join(t.scope)}::from_json_value({j}, {target}, {path})"
    e, x, p = f"j{depth}", f"x{depth}", f"p{depth}"
    if isinstance(t, Seq):
        inner = json_from_expr(t.elem, e, x, p, depth + 1)
        return (f"::hrc::idl::json_detail::seq_from_json({j}, {target}, {path}, {t.bound or 0}, "
                f"[&](const nlohmann::json& {e}, auto& {x}, const std::string& {p}) {{ return {inner}; }})")
    inner_t = Arr(t.elem, t.dims[1:]) if len(t.dims) > 1 else t.elem
    inner = json_from_expr(inner_t, e, x, p, depth + 1)
    return (f"::hrc::idl::json_detail::array_from_json({j}, {target}, {path}, "
            f"[&](const nlohmann::json& {e}, auto& {x}, const std::string& {p}) {{ return {inner}; }})")


def emit_json_header(idl: IdlFile, stem: str, stem_of) -> str:
    L = [HEADER_BANNER.format(src=os.path.basename(idl.path)), "#pragma once", "",
         "#include <optional>", "#include <string>", "", "#include <nlohmann/json.hpp>", "",
         '#include "hrc_idl/json_base.hpp"', f'#include "hrc_idl/{stem}.hpp"']
    for inc in idl.includes:
        L.append(f'#include "hrc_idl/{stem_of(inc)}_json.hpp"')
    L.append("")
    for item in idl.items:
        if isinstance(item, ConstDef):
            continue
        what = "enumerator name" if isinstance(item, EnumDef) else "object with one member per field"
        L.append(open_ns(item.scope))
        L.append(f"/// {item.full} as JSON ({what}).")
        L.append(f"nlohmann::json to_json_value(const {item.name}& v);")
        L.append(f"/// Parses {item.full} from JSON; the error names the field path and the expected type, range or")
        L.append("/// enumerators. Unknown fields are errors; missing fields keep their default value.")
        L.append(f"std::optional<std::string> from_json_value(const nlohmann::json& j, {item.name}& v, "
                 "const std::string& path = {});")
        L.append(close_ns(item.scope))
        L.append("")
    return "\n".join(L) + "\n"


def emit_json_source(idl: IdlFile, stem: str) -> str:
    L = [HEADER_BANNER.format(src=os.path.basename(idl.path)), f'#include "hrc_idl/{stem}_json.hpp"', ""]
    for item in idl.items:
        if isinstance(item, ConstDef):
            continue
        L.append(open_ns(item.scope))
        if isinstance(item, EnumDef):
            names = ", ".join(item.enumerators)
            L.append(f"nlohmann::json to_json_value(const {item.name}& v) {{")
            L.append("  const auto n = static_cast<std::uint32_t>(v);")
            L.append(f"  if (n >= {len(item.enumerators)}u) return n;  // not an enumerator: keep the number")
            L.append("  return std::string(to_string(v));")
            L.append("}")
            L.append("")
            L.append(f"std::optional<std::string> from_json_value(const nlohmann::json& j, {item.name}& v, "
                     "const std::string& path) {")
            L.append("  if (j.is_string()) {")
            L.append("    const auto& s = j.get_ref<const std::string&>();")
            for e in item.enumerators:
                L.append(f"    if (s == {cstr(e)}) {{ v = {item.name}::{e}; return std::nullopt; }}")
            L.append("  }")
            L.append(f"  return ::hrc::idl::json_detail::expected(path, {cstr('one of ' + item.full + ' {' + names + '}')}, j);")
            L.append("}")
        else:
            L.append(f"nlohmann::json to_json_value([[maybe_unused]] const {item.name}& v) {{")
            L.append("  nlohmann::json j = nlohmann::json::object();")
            for m in item.members:
                L.append(f"  j[{cstr(m.name)}] = ::hrc::idl::json_detail::to_json(v.{m.name});")
            L.append("  return j;")
            L.append("}")
            L.append("")
            L.append(f"std::optional<std::string> from_json_value(const nlohmann::json& j, "
                     f"[[maybe_unused]] {item.name}& v, const std::string& path) {{")
            L.append(f"  if (!j.is_object()) return ::hrc::idl::json_detail::expected(path, "
                     f"{cstr('object (' + item.full + ')')}, j);")
            L.append("  for (auto it = j.begin(); it != j.end(); ++it) {")
            L.append("    const std::string& key = it.key();")
            L.append("    [[maybe_unused]] const nlohmann::json& val = it.value();")
            L.append("    std::optional<std::string> err;")
            first = True
            for m in item.members:
                kw = "if" if first else "} else if"
                first = False
                L.append(f"    {kw} (key == {cstr(m.name)}) {{")
                L.append(f"      const std::string p = ::hrc::idl::json_detail::field(path, {cstr(m.name)});")
                L.append(f"      err = {json_from_expr(m.type, 'val', 'v.' + m.name, 'p')};")
            fields = ", ".join(m.name for m in item.members)
            L.append(("    } else {" if item.members else "    {"))
            L.append(f"      return ::hrc::idl::json_detail::unknown_field(path, key, {cstr(item.full)}, {cstr(fields)});")
            L.append("    }")
            L.append("    if (err) return err;")
            L.append("  }")
            L.append("  return std::nullopt;")
            L.append("}")
        L.append(close_ns(item.scope))
        L.append("")
    return "\n".join(L) + "\n"


def emit_all_json(files: list[IdlFile], stem_of) -> str:
    L = ["// Generated by tools/idlgen/hrc_idlgen.py. Do not edit.", "#pragma once", ""]
    for f in files:
        L.append(f'#include "hrc_idl/{stem_of(f.path)}_json.hpp"')
    return "\n".join(L) + "\n"


# --------------------------------------------------------------------------------------------- main
def write_if_changed(path: str, content: str) -> None:
    try:
        with open(path, encoding="utf-8") as f:
            if f.read() == content:
                os.utime(path)
                return
    except OSError:
        pass
    with open(path, "w", encoding="utf-8") as f:
        f.write(content)


def generate(paths: list[str], include_dirs: list[str], out_dir: str, all_types: bool) -> list[IdlFile]:
    parser = Parser(include_dirs)
    files = [parser.parse_file(p) for p in paths]
    stems = {}
    for f in parser.files.values():
        stems[f.path] = os.path.splitext(os.path.basename(f.path))[0]
    for f in files:
        clash = [p for p, s in stems.items() if s == stems[f.path] and p != f.path]
        if clash:
            raise IdlError(f"{f.path}: error: file name clashes with {clash[0]} (generated headers would collide)")

    def stem_of(p: str) -> str:
        return stems[os.path.realpath(p)]

    gen = os.path.join(out_dir, "hrc_idl")
    os.makedirs(gen, exist_ok=True)
    for f in files:
        st = stem_of(f.path)
        write_if_changed(os.path.join(gen, f"{st}.hpp"), emit_header(f, st, stem_of))
        write_if_changed(os.path.join(gen, f"{st}.cpp"), emit_source(f, st))
        write_if_changed(os.path.join(gen, f"{st}_samples.hpp"), emit_samples_header(f, st))
        write_if_changed(os.path.join(gen, f"{st}_samples.cpp"), emit_samples_source(f, st, stem_of))
        write_if_changed(os.path.join(gen, f"{st}_json.hpp"), emit_json_header(f, st, stem_of))
        write_if_changed(os.path.join(gen, f"{st}_json.cpp"), emit_json_source(f, st))
    write_if_changed(os.path.join(gen, "samples.hpp"), SAMPLES_BASE)
    write_if_changed(os.path.join(gen, "json_base.hpp"), JSON_BASE)
    if all_types:
        write_if_changed(os.path.join(gen, "all_types.hpp"), emit_all_types(files, stem_of))
        write_if_changed(os.path.join(gen, "type_list.hpp"), emit_type_list(files))
        write_if_changed(os.path.join(gen, "all_samples.hpp"), emit_all_samples(files, stem_of))
        write_if_changed(os.path.join(gen, "all_json.hpp"), emit_all_json(files, stem_of))
    return files


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help="IDL files to generate code for")
    ap.add_argument("--out-dir", default=".", help="output root; files go to <out-dir>/hrc_idl/")
    ap.add_argument("-I", dest="include_dirs", action="append", default=[], help="#include search directory")
    ap.add_argument("--all-types", action="store_true", help="also write all_types.hpp and all_samples.hpp")
    ap.add_argument("--check", action="store_true", help="parse and check only, write nothing")
    args = ap.parse_args(argv)
    try:
        if args.check:
            p = Parser(args.include_dirs)
            for f in args.files:
                p.parse_file(f)
        else:
            generate(args.files, args.include_dirs, args.out_dir, args.all_types)
    except IdlError as e:
        print(f"hrc_idlgen: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
