"""Reading the scene language's tokens: words, numbers, expressions, vectors and surface blocks, each
error naming its file, line and column."""

from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np

from wgshade.formats.rayshade.language import (
    DEFAULT_SURFACE,
    FUNCTIONS,
    NAMED_CONSTANTS,
    NEW_SURFACE,
    RESERVED_WORDS,
    STATEMENT_WORDS,
    SURFACE_PROPERTIES,
    SURFACE_SYNONYMS,
    TRANSFORMS,
    ParseState,
    Tessellation,
)
from wgshade.formats.rayshade.tokens import MAX_NESTING, ParseError, SceneFileWarning, Token
from wgshade.scene.materials import Material


class TokenReader:
    """What every statement reads with: the tokens, from a position, and the scene's state being
    built."""

    def __init__(self, tokens: list[Token], file: str, tessellation: Tessellation | None) -> None:
        self.tokens = tokens
        self.position = 0
        self.file = file
        # The caller's tessellation (a command-line flag) overrides the file's statements.
        self.tessellation = tessellation if tessellation is not None else Tessellation()
        self.tessellation_fixed = tessellation is not None
        self.state = ParseState()
        self.depth = 0

    # ----- tokens

    def peek(self, offset: int = 0) -> Token | None:
        index = self.position + offset
        return self.tokens[index] if index < len(self.tokens) else None

    def next(self, what: str) -> Token:
        token = self.peek()
        if token is None:
            raise self.end_of_file(what)
        self.position += 1
        return token

    def end_of_file(self, what: str) -> ParseError:
        """The file ended where `what` was expected: said at its last token's line."""
        if not self.tokens:
            return ParseError(None, f"unexpected end of file, expected {what}", self.file)
        last = self.tokens[-1]
        return ParseError(last, f"the file ends after {last.text!r}, where {what} was expected")

    def warn_once(self, kind: str, token: Token, message: str) -> None:
        if kind not in self.state.warned:
            self.state.warned.add(kind)
            warnings.warn(f"{token.where()}: {message}", SceneFileWarning, stacklevel=2)

    def at_number(self) -> bool:
        token = self.peek()
        if token is None:
            return False
        if token.kind == "number" or token.text in ("(", "-", "+"):
            return True
        return token.kind == "word" and (token.text in self.state.defines
                                         or token.text in NAMED_CONSTANTS)

    def word(self, what: str) -> Token:
        token = self.next(what)
        if token.kind != "word":
            raise ParseError(token, f"expected {what}, got {token.text!r}")
        return token

    # ----- numbers and expressions

    def number(self, what: str = "a number") -> float:
        token = self.peek()
        if token is None:
            raise self.end_of_file(what)
        value = self._unary(what)
        if not math.isfinite(value):
            raise ParseError(token, f"{what} is not a finite number")
        return value

    def numbers(self, count: int, what: str) -> list[float]:
        return [self.number(what) for _ in range(count)]

    def vector(self, what: str) -> np.ndarray:
        return np.array(self.numbers(3, what))

    def _primary(self, what: str) -> float:
        token = self.next(what)
        if token.kind == "number":
            return float(token.text)
        if token.text == "(":
            self.depth += 1
            if self.depth > MAX_NESTING:
                raise ParseError(token, "expression nested too deeply")
            value = self._expression(what)
            self.depth -= 1
            closing = self.next("')'")
            if closing.text != ")":
                raise ParseError(closing, f"expected ')', got {closing.text!r}")
            return value
        if token.kind == "word":
            if token.text in self.state.defines:
                return self.state.defines[token.text]
            if token.text in NAMED_CONSTANTS:
                return NAMED_CONSTANTS[token.text]
            if token.text in FUNCTIONS and self.peek() is not None and self.peek().text == "(":
                argument = self._primary(what)
                try:
                    return float(FUNCTIONS[token.text](argument))
                except (ValueError, OverflowError):
                    raise ParseError(token, f"{token.text}({argument}) is undefined") from None
        raise ParseError(token, f"expected {what}, got {token.text!r}")

    def _unary(self, what: str) -> float:
        token = self.peek()
        if token is not None and token.text in ("-", "+"):
            self.position += 1
            self.depth += 1
            if self.depth > MAX_NESTING:
                raise ParseError(token, "expression nested too deeply")
            value = self._unary(what)
            self.depth -= 1
            return -value if token.text == "-" else value
        return self._primary(what)

    def _power(self, what: str) -> float:
        base = self._unary(what)
        token = self.peek()
        if token is not None and token.text == "^":
            self.position += 1
            exponent = self._power(what)
            try:
                return float(math.pow(base, exponent))
            except (ValueError, OverflowError):
                raise ParseError(token, f"{base} ^ {exponent} is undefined") from None
        return base

    def _term(self, what: str) -> float:
        value = self._power(what)
        while (token := self.peek()) is not None and token.text in ("*", "/", "%"):
            self.position += 1
            right = self._power(what)
            if token.text == "*":
                value *= right
            elif right == 0:
                raise ParseError(token, "division by zero")
            else:
                value = value / right if token.text == "/" else math.fmod(value, right)
        return value

    def _expression(self, what: str) -> float:
        value = self._term(what)
        while (token := self.peek()) is not None and token.text in ("+", "-"):
            self.position += 1
            right = self._term(what)
            value = value + right if token.text == "+" else value - right
        return value

    def angle(self, what: str) -> float:
        token = self.peek()
        value = self.number(what)
        if not 0.0 < value < 180.0:
            raise ParseError(token, f"{what} must be between 0 and 180 degrees, got {value:g}")
        return value

    def count(self, what: str, low: int, high: int) -> int:
        token = self.peek()
        value = self.number(what)
        if value != int(value) or not low <= value <= high:
            raise ParseError(token, f"{what} must be a whole number from {low} to {high}")
        return int(value)

    def choice(self, allowed: tuple[str, ...]) -> str:
        token = self.word(" or ".join(allowed))
        if token.text not in allowed:
            raise ParseError(token, f"expected {' or '.join(allowed)}, got {token.text!r}")
        return token.text

    def surface_properties(self, surface: Material, start: Token) -> Material:
        values: dict[str, object] = {}
        while (token := self.peek()) is not None and (token.text in SURFACE_PROPERTIES
                                                      or token.text in SURFACE_SYNONYMS):
            self.position += 1
            if token.text in SURFACE_SYNONYMS:
                token = replace(token, text=SURFACE_SYNONYMS[token.text])
            count = SURFACE_PROPERTIES[token.text]
            numbers = self.numbers(count, f"{token.text} value")
            if token.text in ("ambient", "diffuse", "specular"):
                values[token.text] = tuple(numbers)
            elif token.text == "specpow":
                if numbers[0] < 0:
                    raise ParseError(token, "specpow must be >= 0")
                values["specpow"] = numbers[0]
            elif token.text == "reflect":
                values["reflect"] = numbers[0]
                if numbers[0] > 0 and self.state.reflect_token is None:
                    self.state.reflect_token = token
            elif token.text in ("transp", "index", "extinct"):
                values[token.text] = numbers[0]
                if token.text == "transp" and numbers[0] > 0 and self.state.transp_token is None:
                    self.state.transp_token = token
            elif token.text == "body":
                values["body"] = tuple(numbers)
            elif token.text == "translu":     # Rayshade's translucency: K, colour, stexp
                values["translucency"], values["stexp"] = numbers[0], numbers[4]
                values["translucent"] = tuple(numbers[1:4])
            elif token.text == "noshadow":
                values["shadowed"] = False
            elif token.text == "roughness":   # wgshade's physical model
                values["roughness"] = numbers[0]
            elif token.text == "conductor":
                values["conductor"] = (tuple(numbers[:3]), tuple(numbers[3:]))
            elif token.text == "emit":        # wgshade's radiosity
                values["emit"] = tuple(numbers)
        return replace(surface, **values)  # type: ignore[arg-type]

    def surface_spec(self, required: bool = False) -> Material | None:
        """An optional surface after a primitive's keyword: a name, inline properties, or a
        name followed by properties that modify a copy of it."""
        token = self.peek()
        if token is None:
            if required:
                raise self.end_of_file("a surface")
            return None
        if token.text == "cursurf":   # the current surface (Rayshade's CopyCurSurf)
            self.position += 1
            return self.surface_properties(self.state.current_surfaces[-1] or DEFAULT_SURFACE,
                                           token)
        if token.kind == "word" and token.text in self.state.surfaces:
            self.position += 1
            return self.surface_properties(self.state.surfaces[token.text], token)
        if token.text in SURFACE_PROPERTIES or token.text in SURFACE_SYNONYMS:
            return self.surface_properties(NEW_SURFACE, token)
        if token.text in RESERVED_WORDS and not required:
            return None
        if required or (token.kind == "word" and token.text not in self.state.named
                        and token.text not in self.state.defines
                        and token.text not in NAMED_CONSTANTS
                        and token.text not in FUNCTIONS and self._followed_by_value()):
            raise ParseError(token, f"unknown surface {token.text!r}")
        return None

    def _followed_by_value(self) -> bool:
        after = self.peek(1)
        return after is not None and (after.kind in ("number", "string") or after.text == "(")

    def skip_to_keyword(self) -> None:
        """Past what a skipped object holds (its transforms too), to the next statement."""
        while (token := self.peek()) is not None and (
                token.text not in STATEMENT_WORDS or token.text in TRANSFORMS + ("texture",)):
            self.position += 1

    def skip_texture_arguments(self) -> None:
        """A texture's arguments (after its name), whatever they are (numbers, words, file
        names quoted or not), up to the next statement, transform or texture."""
        while (token := self.peek()) is not None and token.text not in STATEMENT_WORDS:
            self.position += 1
