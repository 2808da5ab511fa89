"""The scene language's tokens: numbers, words, strings and includes, each with its file, line and column for errors."""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, replace

from wgshade.scene.errors import InputError


class SceneFileWarning(UserWarning):
    """Something in a scene file that a rasteriser cannot draw as written."""


@dataclass(frozen=True)
class Token:
    text: str
    kind: str  # "number", "word", "string", "(", ")", ","
    file: str
    line: int
    column: int

    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


class ParseError(InputError):
    def __init__(self, token: Token | None, message: str, file: str = "") -> None:
        where = token.where() if token is not None else f"{file}: end of file"
        super().__init__(f"{where}: {message}")


MAX_INCLUDE_DEPTH = 16
MAX_NESTING = 64
MAX_TOKENS = 5_000_000

_TOKEN = re.compile(r"""
    (?P<space>[ \t\r\f\v]+)
  | (?P<newline>\n)
  | (?P<comment>/\*)
  | (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)
  | (?P<word>[A-Za-z_][A-Za-z0-9_.\-]*)
  | (?P<string>"[^"\n]*")
  | (?P<punct>[()\[\],+\-*/^%])
""", re.VERBOSE)


def tokenize(text: str, file: str, depth: int = 0, including: tuple[str, ...] | None = None,
             macros: dict[str, list[Token]] | None = None) -> list[Token]:
    """Tokens of a file, with #include expanded and object-like #define applied.

    `including` is the chain of files (real paths) that led here, the file itself last; a
    #define holds from where it stands to the end of the whole scene, across includes."""
    if depth > MAX_INCLUDE_DEPTH:
        raise InputError(f"{file}: includes nested more than {MAX_INCLUDE_DEPTH} deep")
    if including is None:
        including = (os.path.realpath(file),)
    tokens: list[Token] = []
    macros = {} if macros is None else macros
    line, line_start, position = 1, 0, 0
    at_line_start = True
    while position < len(text):
        column = position - line_start + 1
        if at_line_start and text.startswith("#", position):
            end = text.find("\n", position)
            end = len(text) if end < 0 else end
            directive = text[position + 1:end].strip()
            here = Token("#", "word", file, line, column)
            if directive.startswith("include"):
                match = re.fullmatch(r'include\s+[<"]([^">]+)[">]', directive)
                if not match:
                    raise ParseError(here, 'expected #include "file"')
                path = os.path.join(os.path.dirname(file), match.group(1))
                real = os.path.realpath(path)
                if real in including:
                    chain = including[including.index(real):] + (real,)
                    raise ParseError(here, "include cycle: " + " -> ".join(
                        os.path.basename(name) for name in chain))
                if not os.path.isfile(path):
                    raise ParseError(here, f"include file {match.group(1)} not found")
                try:
                    with open(path, encoding="utf-8", errors="replace") as stream:
                        included = stream.read()
                except OSError as error:
                    raise ParseError(here, f"cannot read {match.group(1)}: {error.strerror}") \
                        from None
                tokens += tokenize(included, path, depth + 1, including + (real,), macros)
            elif directive.startswith("define"):
                parts = directive.split(None, 2)
                if len(parts) < 2 or not re.fullmatch(r"[A-Za-z_]\w*", parts[1]):
                    raise ParseError(here, "expected #define NAME VALUE")
                body = tokenize(parts[2] if len(parts) > 2 else "", file, depth + 1, including,
                                dict(macros))
                macros[parts[1]] = [replace(t, line=line) for t in body]
            # Any other line starting with # is a comment.
            position = end
            continue
        match = _TOKEN.match(text, position)
        if match is None:
            raise ParseError(Token(text[position], "?", file, line, column),
                             f"unexpected character {text[position]!r}")
        kind = match.lastgroup
        value = match.group()
        if kind == "newline":
            line += 1
            line_start = match.end()
            at_line_start = True
            position = match.end()
            continue
        if kind != "space":
            at_line_start = False
        if kind == "comment":
            end = text.find("*/", position + 2)
            if end < 0:
                raise ParseError(Token("/*", "?", file, line, column), "unterminated comment")
            for offset in [m.start() for m in re.finditer("\n", text[position:end])]:
                line += 1
                line_start = position + offset + 1
            position = end + 2
            continue
        if kind != "space":
            token = Token(value, "punct" if kind == "punct" else kind or "?", file, line, column)
            if kind == "word" and value in macros:
                tokens += [replace(t, line=line, column=column) for t in macros[value]]
            else:
                tokens.append(token)
            if len(tokens) > MAX_TOKENS:
                raise ParseError(token, "scene file too large")
        position = match.end()
    return tokens
