"""ROM contents of the RTL, and the script that writes them as $readmemh files.

The bit-exact model reads the same tables from here, so RTL and model cannot disagree on a ROM.

    python -m sampler_uvm.dut.roms OUT_DIR --lut-bits 10 --interp 0
"""

from __future__ import annotations

import argparse
import hashlib
import os
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # dut.profile reads ports, which read the model, which reads these tables
    from sampler_uvm.dut.profile import RomTable

# fixed_inv_sqrt_newton's seed ROM is indexed by the 6 bits below the sign of the normalised
# input x in [0.25, 1): 48 used entries, worst seed error 1.5e-2 (interval [1/4, 17/64)).
INV_SQRT_SEED_BITS = 6
INV_SQRT_SEED_FILE = "inv_sqrt_seed.hex"


def _inv_sqrt_seed_table() -> np.ndarray:
    index = np.arange(1 << INV_SQRT_SEED_BITS)
    low = index / (1 << INV_SQRT_SEED_BITS)
    high = (index + 1) / (1 << INV_SQRT_SEED_BITS)
    used = low >= 0.25
    # 2 / (sqrt(a) + sqrt(b)) minimises the worst relative error of a constant over [a, b) and
    # lies below 1/sqrt(x) on the whole interval's left end, so the Q2.30 value fits 2^31.
    seed = np.where(used, 2.0 / (np.sqrt(np.where(used, low, 1.0)) + np.sqrt(high)), 0.0)
    return np.floor(seed * (1 << 30)).astype(np.int64)


INV_SQRT_SEED_TABLE = _inv_sqrt_seed_table()


def sincos_file_name(lut_bits: int, interp: int) -> str:
    """Must match the ROM_FILE localparam built in sincos_lut.v."""
    return f"sincos_lut_b{lut_bits:02d}_i{interp}.hex"


@cache
def sin_table(lut_bits: int, interp: int) -> np.ndarray:
    """sin(2 pi k / 2^lut_bits) in Q1.31 (INTERP = 1), or at bin centres k + 1/2 (INTERP = 0)."""
    entries = 1 << lut_bits
    phase = (np.arange(entries) + (0.0 if interp else 0.5)) / entries
    limit = (1 << 31) - 1
    table = np.clip(np.rint(np.sin(2.0 * np.pi * phase) * (1 << 31)), -limit, limit)
    table = table.astype(np.int64)
    table.setflags(write=False)
    return table


def _hex_words(values: np.ndarray, width_bits: int) -> str:
    mask = (1 << width_bits) - 1
    digits = width_bits // 4
    return "".join(f"{int(v) & mask:0{digits}x}\n" for v in values)


@cache
def images(lut_bits: int, interp: int) -> dict[str, str]:
    """The $readmemh text of each ROM of one configuration, by file name: what a build reads,
    and so what a recorded figure of that build depends on (not this module's text)."""
    table = sin_table(lut_bits, interp)
    if interp:
        # {S[k+1], S[k]} in one 64-bit word: one read gives both interpolation endpoints.
        low = table & 0xFFFFFFFF
        high = np.roll(table, -1) & 0xFFFFFFFF
        words, width = (high << 32) | low, 64
    else:
        words, width = table, 32
    return {sincos_file_name(lut_bits, interp): _hex_words(words, width),
            INV_SQRT_SEED_FILE: _hex_words(INV_SQRT_SEED_TABLE, 32)}


def images_digest(lut_bits: int, interp: int) -> bytes:
    """One digest of a configuration's ROM images, for the keys of recorded figures."""
    digest = hashlib.sha256()
    for name, text in sorted(images(lut_bits, interp).items()):
        digest.update(name.encode() + b"\0" + text.encode() + b"\0")
    return digest.digest()


def write_roms(out_dir: Path, lut_bits: int, interp: int) -> list[Path]:
    """Write the inverse-sqrt seed ROM and the sin/cos ROM for one configuration."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, text in images(lut_bits, interp).items():
        _write_if_changed(out_dir / name, text)
        paths.append(out_dir / name)
    return paths


def table_image(table: RomTable) -> str:
    """The $readmemh text of a ROM a profile describes by its contents (dut.profile.RomTable)."""
    x = np.maximum((np.arange(table.entries) + table.offset) / table.entries, table.floor)
    value = {"inv_sqrt": 1.0 / np.sqrt(x)}[table.function] * table.scale
    code = np.trunc(np.minimum(value, table.saturate) * 2.0 ** table.format.frac)
    return _hex_words(code.astype(np.int64), table.format.bits)


def image_differences(first: str, second: str) -> list[int]:
    """Entries (line numbers from 0) where two $readmemh images hold different words."""
    a = [int(w, 16) for w in first.split()]
    b = [int(w, 16) for w in second.split()]
    return [i for i in range(max(len(a), len(b)))
            if i >= len(a) or i >= len(b) or a[i] != b[i]]


def _write_if_changed(path: Path, text: str) -> None:
    """A simulation running from the same folder may be reading the file: leave it alone when
    it already holds text, else replace it whole (never half written)."""
    if path.exists() and path.read_text() == text:
        return
    partial = path.with_suffix(f".{os.getpid()}.tmp")
    partial.write_text(text)
    partial.replace(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--lut-bits", type=int, default=10)
    parser.add_argument("--interp", type=int, choices=(0, 1), default=0)
    args = parser.parse_args()
    for path in write_roms(args.out_dir, args.lut_bits, args.interp):
        print(path)


if __name__ == "__main__":
    main()
