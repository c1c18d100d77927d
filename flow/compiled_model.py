"""The bit-exact model compiled: dut/model.py's sample(), ggx_vndf() and scrambled_sobol() as
one C++ kernel per request (compiled_model.cpp, g++ on first use into build/kernels/, once per
checkout and source digest).

dut/model.py stays the reference the RTL tests cite; this is the same arithmetic for the
statistics at scale, held equal to it bit for bit by tests/test_compiled_model.py (golden
vectors, the corner corpus, 10^6 random requests per configuration of the sweep). The inputs
are the ports' words: request fields outside their port's range are an error here, where the
numpy model would go on computing something no RTL can be asked.
"""

from __future__ import annotations

import ctypes
from functools import cache
from pathlib import Path

import numpy as np
import numpy.typing as npt

from sampler_uvm.dut import model, roms
from sampler_uvm.flow import toolchain

KERNEL = Path(__file__).with_name("compiled_model.cpp")
# The kernel is integer arithmetic only, so the machine's own instruction set changes its speed
# and never its results (the scrambling's 32-bit loop becomes AVX2 where the CPU has it: 7x on
# that loop here); the float kernels of stats/ keep the portable flags, since there it would
# fuse multiply-adds.
MACHINE_FLAGS = ("-march=native",)
_UINT32 = (0, (1 << 32) - 1)
_INT32 = (-(1 << 31), (1 << 31) - 1)


@cache
def _kernel() -> ctypes.CDLL:
    library = toolchain.compiled_library(KERNEL, Path("build") / "kernels", MACHINE_FLAGS)
    pointer, count = ctypes.c_void_p, ctypes.c_uint64
    library.compiled_ggx_vndf.argtypes = [pointer] * 4 + [count] + [pointer] * 5
    library.compiled_sample.argtypes = [pointer] * 4 + [count] + [pointer] * 5
    library.compiled_scrambled_sobol.argtypes = [pointer] * 2 + [count] + [pointer] * 2
    for function in (library.compiled_ggx_vndf, library.compiled_sample,
                     library.compiled_scrambled_sobol):
        function.restype = None
    return library


def _port_words(values: npt.ArrayLike, name: str, dtype: type, shape: tuple[int, ...]
                ) -> np.ndarray:
    """values as a contiguous array of the port's word type, after checking its shape and that
    every value fits the port."""
    array = np.asarray(values)
    if array.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {array.shape}")
    if array.dtype != dtype and array.size:
        if not np.issubdtype(array.dtype, np.integer):
            raise ValueError(f"{name}: expected integer words, got dtype {array.dtype}")
        low, high = _UINT32 if dtype == np.uint32 else _INT32
        if array.min() < low or array.max() > high:
            raise ValueError(f"{name}: values must lie in [{low}, {high}] (the port's width), "
                             f"got [{array.min()}, {array.max()}]")
    return np.ascontiguousarray(array, dtype=dtype)


@cache
def _tables(config: model.SamplerConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The configuration's parameters in compiled_model.cpp's order, and its two ROM tables."""
    parameters = np.array([config.lut_bits, config.interp, config.nr_iters, config.mul_wide,
                           config.mul_narrow, config.cap_width, config.visible_guard],
                          dtype=np.int32)
    sin_table = np.ascontiguousarray(roms.sin_table(config.lut_bits, config.interp),
                                     dtype=np.int64)
    seed_table = np.ascontiguousarray(roms.INV_SQRT_SEED_TABLE, dtype=np.int64)
    return parameters, sin_table, seed_table


def _vndf_call(function: str, first: npt.ArrayLike, second: npt.ArrayLike,
               names: tuple[str, str], alpha_q31: npt.ArrayLike, wi_q31: npt.ArrayLike,
               config: model.SamplerConfig) -> tuple[np.ndarray, np.ndarray]:
    count = len(np.asarray(alpha_q31))
    words = [_port_words(first, names[0], np.uint32, (count,)),
             _port_words(second, names[1], np.uint32, (count,)),
             _port_words(alpha_q31, "alpha_q31", np.int32, (count,)),
             _port_words(wi_q31, "wi_q31", np.int32, (count, 3))]
    h = np.empty((count, 3), dtype=np.int32)
    error = np.empty(count, dtype=np.uint8)
    tables = _tables(config)
    getattr(_kernel(), function)(*(w.ctypes.data for w in words), count,
                                 *(t.ctypes.data for t in tables), h.ctypes.data,
                                 error.ctypes.data)
    return h, error.view(bool)


def sample(sample_index: npt.ArrayLike, pixel_id: npt.ArrayLike, alpha_q31: npt.ArrayLike,
           wi_q31: npt.ArrayLike, config: model.SamplerConfig = model.PAPER_CONFIG
           ) -> tuple[np.ndarray, np.ndarray]:
    """model.sample: (h_q31 (N, 3) int32, error (N,) bool) for each request."""
    return _vndf_call("compiled_sample", sample_index, pixel_id, ("sample_index", "pixel_id"),
                      alpha_q31, wi_q31, config)


def ggx_vndf_with_error(u0_u32: npt.ArrayLike, u1_u32: npt.ArrayLike, alpha_q31: npt.ArrayLike,
                        wi_q31: npt.ArrayLike, config: model.SamplerConfig = model.PAPER_CONFIG
                        ) -> tuple[np.ndarray, np.ndarray]:
    """model.ggx_vndf with model.ggx_vndf_error: (h_q31 (N, 3) int32, error (N,) bool)."""
    return _vndf_call("compiled_ggx_vndf", u0_u32, u1_u32, ("u0_u32", "u1_u32"), alpha_q31,
                      wi_q31, config)


def ggx_vndf(u0_u32: npt.ArrayLike, u1_u32: npt.ArrayLike, alpha_q31: npt.ArrayLike,
             wi_q31: npt.ArrayLike, config: model.SamplerConfig = model.PAPER_CONFIG
             ) -> np.ndarray:
    """model.ggx_vndf: int32 (N, 3) Q1.31 unit half-vectors; error requests give (0, 0, 1)."""
    return ggx_vndf_with_error(u0_u32, u1_u32, alpha_q31, wi_q31, config)[0]


def scrambled_sobol(sample_index: npt.ArrayLike, pixel_id: npt.ArrayLike
                    ) -> tuple[np.ndarray, np.ndarray]:
    """model.scrambled_sobol: (u0_u32, u1_u32) of each request."""
    count = len(np.asarray(sample_index))
    index = _port_words(sample_index, "sample_index", np.uint32, (count,))
    pixel = _port_words(pixel_id, "pixel_id", np.uint32, (count,))
    u0 = np.empty(count, dtype=np.uint32)
    u1 = np.empty(count, dtype=np.uint32)
    _kernel().compiled_scrambled_sobol(index.ctypes.data, pixel.ctypes.data, count,
                                       u0.ctypes.data, u1.ctypes.data)
    return u0, u1
