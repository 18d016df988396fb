"""Typst math of derived expressions: sympy expressions, polynomials and numbers as Typst math source.

sympy has no Typst printer; :func:`typst_math` is a small one for what the
derivations of :mod:`reports.run.derive` hold — sums, products, powers,
quotients, rationals, ``sign``/``Abs``/``tanh``/``sat`` and the toolkit's
symbol names (``P_n``, ``S_DOB``, ``u_eq``, ``lambda1``, ``y^(2)``,
``int_e``, ``sigma``) — and for :class:`design.plant.polynomial.Poly`,
:class:`fractions.Fraction`, ``int``, ``float`` and ``str``.

The output is safe to evaluate as Typst math (``eval(text, mode: "math")``):
it holds only numbers, the operators ``+ - / ^ _ ( ) ,``, single Latin
letters, Typst's Greek letter names and a fixed set of Typst math functions
(``abs``, ``tanh``, ``sqrt``, ``integral``, ``dif``, ``times``, ``exp``, …);
every other name, and every string, is a quoted Typst string with ``\\`` and
``"`` escaped, so a name cannot inject markup or code.

Coefficients are exact: integers, terminating decimals of at most 12
significant digits, else fractions; rationals with denominators above 10^6
(rounded Butterworth coefficients) are shown with 10 significant digits. A
numeric rational function of s is shown as ``(num)/(den)`` with a monic
denominator, polynomials in descending powers of s.

Examples
--------
>>> import sympy as sp
>>> typst_math(sp.Symbol("P_n") / (1 + sp.Symbol("Q")))
'(P_n)/(Q + 1)'
>>> typst_math(sp.Symbol("u_eq") + 2 * sp.sign(sp.Symbol("S")))
'u_"eq" + 2 "sign"(S)'
"""

from __future__ import annotations

import re
from decimal import Decimal
from fractions import Fraction

import sympy as sp

from design.plant.polynomial import Poly
from design.symbolic import s

from .derivation import numeric_rational

__all__ = ["typst_math", "typst_string", "typst_number"]

#: Typst's names of the Greek letters (math mode).
_GREEK = frozenset(
    "alpha beta gamma delta epsilon zeta eta theta iota kappa lambda mu nu xi omicron pi rho sigma tau "
    "upsilon phi chi psi omega".split()
) | frozenset(
    "Alpha Beta Gamma Delta Epsilon Zeta Eta Theta Iota Kappa Lambda Mu Nu Xi Omicron Pi Rho Sigma Tau "
    "Upsilon Phi Chi Psi Omega".split()
)

#: sympy functions with a Typst math operator of the same meaning.
_FUNCTIONS = {"tanh": "tanh", "sinh": "sinh", "cosh": "cosh", "sin": "sin", "cos": "cos", "tan": "tan",
              "log": "ln", "atan": "arctan"}

_DERIVATIVE = re.compile(r"^(?P<base>.+)\^\((?P<order>\d+)\)$")
_TRAILING_DIGITS = re.compile(r"^(?P<base>[A-Za-z]+?)(?P<index>\d+)$")
_LETTERS = re.compile(r"^[A-Za-z]$")
_SUBSCRIPT = re.compile(r"^[A-Za-z0-9]+$")

#: Symbols the derivations use with a conventional notation.
_SPECIAL = {"int_e": "integral e dif t"}


def typst_string(text: str) -> str:
    """``text`` as a quoted Typst string (upright text in math), ``\\`` and ``"`` escaped.

    Parameters
    ----------
    text : str

    Examples
    --------
    >>> typst_string('a"b')
    '"a\\\\"b"'
    """
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _name(name: str) -> str:
    """A name (base letter or word) as Typst math: a Latin letter, a Greek letter, else upright text."""
    if _LETTERS.match(name) or name in _GREEK:
        return name
    return typst_string(name)


def _symbol(name: str) -> str:
    """A sympy symbol name as Typst math: ``y^(2)`` → ``y^((2))``, ``lambda1`` → ``lambda_1``, ``S_DOB`` → ``S_"DOB"``."""
    if name in _SPECIAL:
        return _SPECIAL[name]
    derivative = _DERIVATIVE.match(name)
    if derivative:
        return f"{_symbol(derivative['base'])}^(({derivative['order']}))"
    base, _, sub = name.partition("_")
    if not sub:
        digits = _TRAILING_DIGITS.match(name)
        if digits and (_LETTERS.match(digits["base"]) or digits["base"] in _GREEK):
            base, sub = digits["base"], digits["index"]
    if not base or not (_LETTERS.match(base) or base in _GREEK):
        return typst_string(name)
    if not sub:
        return base
    if not _SUBSCRIPT.match(sub):
        return typst_string(name)
    if sub.isdigit() or _LETTERS.match(sub):
        return f"{base}_{sub}"
    return f"{base}_{_name(sub)}"


def typst_number(value: Fraction | int | float) -> str:
    """A number as Typst math: an integer, an exact short decimal, a fraction, or 10 significant digits.

    Parameters
    ----------
    value : Fraction, int or float
        Negative values carry a leading ``-``.

    Examples
    --------
    >>> typst_number(Fraction(403, 2)), typst_number(Fraction(1, 3)), typst_number(24)
    ('201.5', '(1)/(3)', '24')
    """
    if isinstance(value, float):
        return _float(value)
    q = Fraction(value)
    if q.denominator == 1:
        return str(q.numerator)
    sign = "-" if q < 0 else ""
    q = abs(q)
    den = q.denominator
    while den % 2 == 0:
        den //= 2
    while den % 5 == 0:
        den //= 5
    if den == 1:  # a terminating decimal: exact
        text = format(Decimal(q.numerator) / Decimal(q.denominator), "f")
        if len(text.replace(".", "").lstrip("0")) <= 12:
            return sign + text
    if q.denominator <= 10**6:
        return f"{sign}({q.numerator})/({q.denominator})"
    return sign + _float(float(q), digits=10)


def _float(x: float, digits: int = 6) -> str:
    text = f"{x:.{digits}g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        return f"{mantissa} times 10^({int(exponent)})"
    return text


def _poly(coeffs, var: str = "s") -> str:
    """A polynomial in descending powers of ``var`` from exact coefficients."""
    n = len(coeffs) - 1
    terms: list[tuple[bool, str]] = []
    for i, c in enumerate(coeffs):
        c = Fraction(c)
        power = n - i
        if c == 0 and n > 0:
            continue
        magnitude = typst_number(abs(c))
        if power == 0:
            text = magnitude
        else:
            monomial = var if power == 1 else f"{var}^({power})"
            text = monomial if abs(c) == 1 else f"{magnitude} {monomial}"
        terms.append((c < 0, text))
    if not terms:
        return "0"
    return _join(terms)


def _join(terms: list[tuple[bool, str]]) -> str:
    negative, first = terms[0]
    out = ("-" if negative else "") + first
    for negative, text in terms[1:]:
        out += (" - " if negative else " + ") + text
    return out


def _atom_needs_parens(expr: sp.Expr) -> bool:
    """Whether ``expr`` needs parentheses as a factor of a product."""
    return isinstance(expr, sp.Add) or (expr.is_Number and expr < 0)


class _Printer:
    """The recursive Typst math printer (one method per expression kind)."""

    def print(self, expr: sp.Basic) -> str:
        if isinstance(expr, sp.Symbol):
            return _symbol(expr.name)
        if isinstance(expr, sp.Integer):
            return str(int(expr))
        if isinstance(expr, sp.Rational):
            return typst_number(Fraction(int(expr.p), int(expr.q)))
        if isinstance(expr, sp.Float):
            return _float(float(expr))
        if expr is sp.pi:
            return "pi"
        if expr is sp.E:
            return "e"
        if expr is sp.I:
            return "i"
        if expr in (sp.oo, -sp.oo):
            return "infinity" if expr is sp.oo else "-infinity"
        if isinstance(expr, sp.Add):
            return self.add(expr)
        if isinstance(expr, sp.Mul):
            return self.mul(expr)
        if isinstance(expr, sp.Pow):
            return self.pow(expr)
        if isinstance(expr, sp.Abs):
            return f"abs({self.print(expr.args[0])})"
        if isinstance(expr, sp.exp):
            return f"e^({self.print(expr.args[0])})"
        if isinstance(expr, sp.Function):
            return self.function(expr)
        if isinstance(expr, sp.Equality):
            return f"{self.print(expr.lhs)} = {self.print(expr.rhs)}"
        return typst_string(sp.sstr(expr))

    def add(self, expr: sp.Add) -> str:
        terms = []
        for term in expr.as_ordered_terms():
            negative = term.could_extract_minus_sign()
            terms.append((negative, self.print(-term if negative else term)))
        return _join(terms)

    def mul(self, expr: sp.Mul) -> str:
        if expr.could_extract_minus_sign():
            inner = self.print(-expr)
            return f"-({inner})" if isinstance(-expr, sp.Add) else f"-{inner}"
        num, den = sp.fraction(expr)
        if den != 1:
            return f"({self.print(num)})/({self.print(den)})"
        factors = expr.as_ordered_factors()
        parts = []
        for f in factors:
            text = self.print(f)
            parts.append(f"({text})" if _atom_needs_parens(f) else text)
        if len(parts) > 1 and parts[0] == "1":
            parts = parts[1:]
        return " ".join(parts)

    def pow(self, expr: sp.Pow) -> str:
        base, exponent = expr.args
        if exponent.is_Rational and exponent < 0:
            return f"(1)/({self.print(base ** -exponent)})"
        if exponent == sp.Rational(1, 2):
            return f"sqrt({self.print(base)})"
        if exponent.is_Rational and not exponent.is_Integer and exponent.p == 1:
            return f"root({exponent.q}, {self.print(base)})"
        text = self.print(base)
        if isinstance(base, (sp.Add, sp.Mul, sp.Pow)) or (base.is_Number and (base < 0 or not base.is_Integer)) \
                or (isinstance(base, sp.Symbol) and _DERIVATIVE.match(base.name)) \
                or (isinstance(base, sp.Symbol) and base.name in _SPECIAL):
            text = f"({text})"
        return f"{text}^({self.print(exponent)})"

    def function(self, expr: sp.Function) -> str:
        name = type(expr).__name__
        args = ", ".join(self.print(a) for a in expr.args)
        if name in _FUNCTIONS:
            return f"{_FUNCTIONS[name]}({args})"
        return f"{typst_string(name)}({args})"


def typst_math(value: object) -> str:
    """Typst math source (for ``$ … $`` or ``eval(…, mode: "math")``) of a derived value.

    Parameters
    ----------
    value : sympy.Basic, design.plant.polynomial.Poly, Fraction, int, float or str
        A numeric rational function of s is shown with a monic denominator;
        a string is upright text; anything else is its ``str`` as text.

    Returns
    -------
    str
        Safe to evaluate (see the module docstring).

    Examples
    --------
    >>> import sympy as sp
    >>> typst_math(24 / (s**3 + 9 * s**2 + 26 * s + 24))
    '(24)/(s^(3) + 9 s^(2) + 26 s + 24)'
    >>> typst_math(sp.Symbol("y^(1)") / 24)
    '(y^((1)))/(24)'
    """
    if isinstance(value, bool):
        return typst_string(str(value))
    if isinstance(value, Poly):
        return _poly(value.coeffs)
    if isinstance(value, (Fraction, int, float)):
        return typst_number(value)
    if isinstance(value, str):
        return typst_string(value)
    if isinstance(value, sp.Basic):
        if isinstance(value, sp.Expr):
            # alike in shape only with derivation.to_text: one reading of the quotient, Typst's own notation
            pair = numeric_rational(value)
            if pair is not None:
                num, den = pair
                if den.coeffs == (Fraction(1),):
                    return _poly(num.coeffs)
                return f"({_poly(num.coeffs)})/({_poly(den.coeffs)})"
        return _Printer().print(value)
    return typst_string(str(value))
