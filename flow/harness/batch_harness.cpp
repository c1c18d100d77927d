// Batch runner for axis_vndf_sampler and its lanes top (axis_vndf_sampler_lanes, SAMPLER_LANES
// requests per beat): streams an array of beats through the Verilated top at one per clock
// (with optional random backpressure on m_axis_tready) and writes the responses. Built as a
// shared library by flow/batch.py, the model's class named Vsampler_top (Verilator --prefix)
// whichever top it is, and called through ctypes. It knows no field layout: each beat is the
// 32-bit words of s_axis_tdata then s_axis_tuser, each response those of m_axis_tdata then
// m_axis_tuser, packed and unpacked by dut/ports.py (TOP, its lanes side by side):
//   requests:  n x kRequestWords uint32
//   responses: n x kResponseWords uint32
// Returns the number of clock cycles used, -1 if the responses stopped coming (a hang), -2 if
// the ROM folder cannot be entered. run_batch_u (below) probes the scrambled Sobol point.
#include <cstdint>
#include <memory>
#include <mutex>
#include <random>
#include <unistd.h>

#include "Vsampler_top.h"
#include "Vsampler_top___024root.h"  // the u probe reads two internal registers
#include "verilated.h"

#ifndef SAMPLER_LANES
#define SAMPLER_LANES 1
#endif

namespace {

constexpr int kLanes = SAMPLER_LANES;
constexpr int kResetCycles = 3;
constexpr int kRequestDataWords = 2 * kLanes;   // s_axis_tdata, 64 bits a lane
constexpr int kRequestWords = kRequestDataWords + 4 * kLanes;  // then s_axis_tuser, 128 a lane
constexpr int kResponseDataWords = 4 * kLanes;  // m_axis_tdata, 128 bits a lane
constexpr int kResponseWords = kResponseDataWords + (65 * kLanes + 31) / 32;  // m_axis_tuser
constexpr uint64_t kHangCycles = 100000;

// A bus of up to 64 bits is one integer in the model, a wider one an array of 32-bit words.
void put(QData& bus, const uint32_t* words) { bus = (QData(words[1]) << 32) | words[0]; }

template <std::size_t N>
void put(VlWide<N>& bus, const uint32_t* words) {
    for (std::size_t word = 0; word < N; ++word) bus[word] = words[word];
}

template <std::size_t N>
void get(const VlWide<N>& bus, uint32_t* words) {
    for (std::size_t word = 0; word < N; ++word) words[word] = bus[word];
}
// Callers may run batches on several threads, one model each; the working directory is
// process-wide, so the ROM-loading first evaluation is done by one thread at a time.
std::mutex rom_load_mutex;

// A clock cycle is two evaluations: inputs and the falling edge together, then the rising edge.
void rising_edge(Vsampler_top& top, VerilatedContext& context) {
    top.clk = 1;
    top.eval();
    context.timeInc(1);
}

void falling_edge(Vsampler_top& top, VerilatedContext& context) {
    top.clk = 0;
    top.eval();
    context.timeInc(1);
}

// A model out of reset, its ROMs loaded from rom_dir; nullptr if rom_dir cannot be entered.
std::unique_ptr<Vsampler_top> make_model(VerilatedContext& context, const char* rom_dir) {
    auto top = std::make_unique<Vsampler_top>(&context);
    top->clk = 0;
    top->rst = 1;
    top->s_axis_tvalid = 0;
    top->m_axis_tready = 1;
    {
        // $readmemh opens the ROM files relative to the working directory, in the first eval
        std::lock_guard<std::mutex> lock(rom_load_mutex);
        char previous_dir[4096];
        if (getcwd(previous_dir, sizeof previous_dir) == nullptr || chdir(rom_dir) != 0) {
            return nullptr;
        }
        top->eval();
        if (chdir(previous_dir) != 0) return nullptr;
    }
    for (int i = 0; i < kResetCycles; ++i) {
        rising_edge(*top, context);
        falling_edge(*top, context);
    }
    top->rst = 0;
    return top;
}

void offer(Vsampler_top& top, const uint32_t* request) {
    static_assert(sizeof(top.s_axis_tdata) == 4 * kRequestDataWords, "s_axis_tdata's words");
    static_assert(sizeof(top.s_axis_tuser) == 4 * (kRequestWords - kRequestDataWords),
                  "s_axis_tuser's words");
    put(top.s_axis_tdata, request);
    put(top.s_axis_tuser, request + kRequestDataWords);
    top.s_axis_tlast = 0;
}

}  // namespace

// The word counts, so that the Python side can check them against the port description.
extern "C" int request_words() { return kRequestWords; }
extern "C" int response_words() { return kResponseWords; }

extern "C" int64_t run_batch(const char* rom_dir, const uint32_t* requests, uint64_t count,
                             uint32_t* responses, double stall_probability, uint64_t seed) {
    auto context = std::make_unique<VerilatedContext>();
    auto top = make_model(*context, rom_dir);
    if (!top) return -2;
    std::mt19937_64 random(seed);
    std::bernoulli_distribution stall(stall_probability);

    uint64_t sent = 0, received = 0, cycles = 0, quiet = 0;
    while (received < count) {
        // clock low: offer the next request and decide tready, then read the handshakes the
        // coming rising edge will see (s_axis_tready depends on m_axis_tready combinationally)
        const bool offering = sent < count;
        if (offering) offer(*top, requests + kRequestWords * sent);
        top->s_axis_tvalid = offering;
        top->m_axis_tready = stall_probability > 0.0 ? !stall(random) : 1;
        falling_edge(*top, *context);
        const bool accepted = offering && top->s_axis_tready;
        if (top->m_axis_tvalid && top->m_axis_tready) {
            static_assert(sizeof(top->m_axis_tdata) == 4 * kResponseDataWords, "m_axis_tdata");
            static_assert(sizeof(top->m_axis_tuser) == 4 * (kResponseWords - kResponseDataWords),
                          "m_axis_tuser's words");
            uint32_t* response = responses + kResponseWords * received;
            get(top->m_axis_tdata, response);
            get(top->m_axis_tuser, response + kResponseDataWords);
            ++received;
            quiet = 0;
        } else if (++quiet > kHangCycles) {
            return -1;
        }
        rising_edge(*top, *context);
        sent += accepted;
        ++cycles;
    }
    top->final();
    return int64_t(cycles);
}

// The simulator's ceiling for this build: the same model clocked `cycles` times with a request
// offered on every cycle and the sink always ready, and nothing else per cycle (no copy in or
// out, no handshake bookkeeping): what run_batch would reach if its per-beat work were free.
// Returns the cycles run, or -2 if the ROM folder cannot be entered.
extern "C" int64_t run_ceiling(const char* rom_dir, const uint32_t* request, uint64_t cycles) {
    auto context = std::make_unique<VerilatedContext>();
    auto top = make_model(*context, rom_dir);
    if (!top) return -2;
    offer(*top, request);
    top->s_axis_tvalid = 1;
    top->m_axis_tready = 1;
    for (uint64_t cycle = 0; cycle < cycles; ++cycle) {
        falling_edge(*top, *context);
        rising_edge(*top, *context);
    }
    top->final();
    return int64_t(cycles);
}

#if SAMPLER_LANES == 1
// The u probe: the same stream without backpressure, recording the RTL's (u0, u1) as they leave
// the per-dimension scramblers, on the cycles the point stage's valid bit is set (both signals
// public in the RTL). u_out: n x 2 uint32. The one-lane top's only: every lane of the lanes top
// computes its point as the top does.
extern "C" int64_t run_batch_u(const char* rom_dir, const uint32_t* requests, uint64_t count,
                               uint32_t* u_out) {
    auto context = std::make_unique<VerilatedContext>();
    auto top = make_model(*context, rom_dir);
    if (!top) return -2;
    auto* root = top->rootp;
    uint64_t sent = 0, captured = 0, cycles = 0;
    while (captured < count) {
        const bool offering = sent < count;
        if (offering) offer(*top, requests + kRequestWords * sent);
        top->s_axis_tvalid = offering;
        top->m_axis_tready = 1;
        falling_edge(*top, *context);
        const bool accepted = offering && top->s_axis_tready;
        rising_edge(*top, *context);
        sent += accepted;
        if (root->axis_vndf_sampler__DOT__point_valid) {
            u_out[2 * captured] = root->axis_vndf_sampler__DOT__u0;
            u_out[2 * captured + 1] = root->axis_vndf_sampler__DOT__u1;
            ++captured;
        }
        if (++cycles > count + kHangCycles) return -1;
    }
    top->final();
    return int64_t(cycles);
}
#endif
