// The sampler's numeric constants, in one place (dut/model.py holds the same values and
// tests/test_model.py checks that the two agree).
`ifndef SAMPLER_CONSTANTS_VH
`define SAMPLER_CONSTANTS_VH

// Laine-Karras permutation (Burley 2020); all even, which makes each step an Owen scramble.
`define LAINE_KARRAS_C0 32'h6C50B47C
`define LAINE_KARRAS_C1 32'hB82F1E52
`define LAINE_KARRAS_C2 32'hC7AFE638
`define LAINE_KARRAS_C3 32'h8D22F6E6

// murmur3 fmix32 multipliers.
`define FMIX32_C0 32'h85EBCA6B
`define FMIX32_C1 32'hC2B2AE35

// Offsets added to pixel_id before fmix32: three independent seeds per pixel.
`define SEED_OFFSET_SHUFFLE 32'h9E3779B9
`define SEED_OFFSET_U0 32'h3C6EF372
`define SEED_OFFSET_U1 32'hDAA66D2B

// 1.0 saturated to Q1.31.
`define Q31_ONE 32'h7FFFFFFF

`endif
