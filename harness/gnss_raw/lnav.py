"""GPS L1 C/A navigation message (LNAV): the fields of subframes 1-3 and of the ionosphere page
(subframe 4, page 18), IS-GPS-200 section 20.3.3 (Figures 20-1 and Tables 20-I, 20-III, 20-X).

A subframe is ten 30-bit words; each carries 24 data bits then 6 parity bits. The receiver
hands them over with the polarity already resolved, data in bits 29..6 of each 32-bit word.
Bits are numbered here as in the ICD: bit 1 is the first (most significant) data bit of
word 1, and word w starts at bit 30 (w - 1) + 1; only data bits are addressed.
"""

from __future__ import annotations

from dataclasses import dataclass

#: The TLM word's preamble.
PREAMBLE = 0x8B
PI_SC = 3.1415926535898  # IS-GPS-200's value of pi, for semicircles


class LnavError(ValueError):
    """A subframe that is not a valid LNAV subframe."""


class _Bits:
    """The 240 data bits of a subframe, addressed by (word, first bit in word, length)."""

    def __init__(self, words: tuple[int, ...]) -> None:
        if len(words) != 10:
            raise LnavError(f"{len(words)} words, an LNAV subframe has 10")
        self.value = 0
        for w in words:
            self.value = (self.value << 24) | ((w >> 6) & 0xFFFFFF)

    def u(self, word: int, bit: int, n: int) -> int:
        """Unsigned field of n bits starting at data bit `bit` (1..24) of word `word` (1..10)."""
        first = (word - 1) * 24 + (bit - 1)
        return (self.value >> (240 - first - n)) & ((1 << n) - 1)

    def s(self, word: int, bit: int, n: int) -> int:
        """Two's-complement field."""
        v = self.u(word, bit, n)
        return v - (1 << n) if v >> (n - 1) else v

    def join(self, word: int, bit: int, n_msb: int, n_lsb: int, signed: bool) -> int:
        """A field split over two words: n_msb bits at (word, bit), the rest in the next word."""
        v = (self.u(word, bit, n_msb) << n_lsb) | self.u(word + 1, 1, n_lsb)
        n = n_msb + n_lsb
        return v - (1 << n) if signed and v >> (n - 1) else v


def subframe_id(words: tuple[int, ...]) -> tuple[int, int]:
    """(subframe ID 1..5, HOW time of week of the next subframe start in s); checks the preamble."""
    b = _Bits(words)
    if b.u(1, 1, 8) != PREAMBLE:
        raise LnavError(f"preamble 0x{b.u(1, 1, 8):02x}, expected 0x8b")
    sid = b.u(2, 20, 3)
    if not 1 <= sid <= 5:
        raise LnavError(f"subframe ID {sid}")
    return sid, b.u(2, 1, 17) * 6


@dataclass(frozen=True)
class Subframe1:
    """Clock, health and accuracy (subframe 1)."""

    week10: int
    ura: int
    health: int
    iodc: int
    tgd: float
    toc: float
    af0: float
    af1: float
    af2: float


@dataclass(frozen=True)
class Subframe2:
    """First half of the orbit (subframe 2)."""

    iode: int
    crs: float
    delta_n: float
    m0: float
    cuc: float
    e: float
    cus: float
    sqrt_a: float
    toe: float
    fit_flag: int


@dataclass(frozen=True)
class Subframe3:
    """Second half of the orbit (subframe 3)."""

    cic: float
    omega0: float
    cis: float
    i0: float
    crc: float
    omega: float
    omega_dot: float
    iode: int
    idot: float


def decode_subframe1(words: tuple[int, ...]) -> Subframe1:
    """Subframe 1 fields in SI units (s, s/s, s/s^2)."""
    b = _Bits(words)
    return Subframe1(
        week10=b.u(3, 1, 10),
        ura=b.u(3, 13, 4),
        health=b.u(3, 17, 6),
        iodc=(b.u(3, 23, 2) << 8) | b.u(8, 1, 8),
        tgd=b.s(7, 17, 8) * 2.0**-31,
        toc=b.u(8, 9, 16) * 16.0,
        af2=b.s(9, 1, 8) * 2.0**-55,
        af1=b.s(9, 9, 16) * 2.0**-43,
        af0=b.s(10, 1, 22) * 2.0**-31,
    )


def decode_subframe2(words: tuple[int, ...]) -> Subframe2:
    """Subframe 2 fields; angles in rad, rates in rad/s."""
    b = _Bits(words)
    return Subframe2(
        iode=b.u(3, 1, 8),
        crs=b.s(3, 9, 16) * 2.0**-5,
        delta_n=b.s(4, 1, 16) * 2.0**-43 * PI_SC,
        m0=b.join(4, 17, 8, 24, True) * 2.0**-31 * PI_SC,
        cuc=b.s(6, 1, 16) * 2.0**-29,
        e=b.join(6, 17, 8, 24, False) * 2.0**-33,
        cus=b.s(8, 1, 16) * 2.0**-29,
        sqrt_a=b.join(8, 17, 8, 24, False) * 2.0**-19,
        toe=b.u(10, 1, 16) * 16.0,
        fit_flag=b.u(10, 17, 1),
    )


def decode_subframe3(words: tuple[int, ...]) -> Subframe3:
    """Subframe 3 fields; angles in rad, rates in rad/s."""
    b = _Bits(words)
    return Subframe3(
        cic=b.s(3, 1, 16) * 2.0**-29,
        omega0=b.join(3, 17, 8, 24, True) * 2.0**-31 * PI_SC,
        cis=b.s(5, 1, 16) * 2.0**-29,
        i0=b.join(5, 17, 8, 24, True) * 2.0**-31 * PI_SC,
        crc=b.s(7, 1, 16) * 2.0**-5,
        omega=b.join(7, 17, 8, 24, True) * 2.0**-31 * PI_SC,
        omega_dot=b.s(9, 1, 24) * 2.0**-43 * PI_SC,
        iode=b.u(10, 1, 8),
        idot=b.s(10, 9, 14) * 2.0**-43 * PI_SC,
    )


def decode_iono_page(words: tuple[int, ...]) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    """Klobuchar (alpha, beta) from subframe 4 page 18 (SV ID 56), None for any other page.
    Units as broadcast: alpha_n in s / semicircle^n, beta_n in s / semicircle^n."""
    b = _Bits(words)
    if b.u(3, 3, 6) != 56:
        return None
    alpha = (
        b.s(3, 9, 8) * 2.0**-30,
        b.s(3, 17, 8) * 2.0**-27,
        b.s(4, 1, 8) * 2.0**-24,
        b.s(4, 9, 8) * 2.0**-24,
    )
    beta = (
        b.s(4, 17, 8) * 2.0**11,
        b.s(5, 1, 8) * 2.0**14,
        b.s(5, 9, 8) * 2.0**16,
        b.s(5, 17, 8) * 2.0**16,
    )
    return alpha, beta
