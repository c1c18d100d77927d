// Batch runner for axis_sobol: one command beat {count, start} and the points it streams at one
// per clock, written as n x 2 uint32 {x0, x1}. Built as a shared library by flow/batch.py and
// called through ctypes. Returns the clock cycles used, -1 if the points stopped coming (a
// hang), -3 if tlast was not on exactly the last point.
#include <cstdint>
#include <memory>

#include "Vaxis_sobol.h"
#include "verilated.h"

namespace {

constexpr int kResetCycles = 3;
constexpr uint64_t kHangCycles = 1000;

void cycle(Vaxis_sobol& top, VerilatedContext& context) {
    top.clk = 0;
    top.eval();
    context.timeInc(1);
    top.clk = 1;
    top.eval();
    context.timeInc(1);
}

}  // namespace

extern "C" int64_t run_sobol(uint32_t start, uint32_t count, uint32_t* points) {
    auto context = std::make_unique<VerilatedContext>();
    auto top = std::make_unique<Vaxis_sobol>(context.get());
    top->rst = 1;
    top->s_axis_tvalid = 0;
    top->m_axis_tready = 1;
    for (int i = 0; i < kResetCycles; ++i) cycle(*top, *context);
    top->rst = 0;
    top->s_axis_tdata = (uint64_t(count) << 32) | start;
    top->s_axis_tvalid = 1;
    uint64_t received = 0, cycles = 0;
    bool command_sent = false;
    while (received < count) {
        top->clk = 0;
        top->eval();
        context->timeInc(1);
        const bool command_taken = !command_sent && top->s_axis_tready;
        if (top->m_axis_tvalid) {
            points[2 * received] = uint32_t(top->m_axis_tdata);
            points[2 * received + 1] = uint32_t(top->m_axis_tdata >> 32);
            if (bool(top->m_axis_tlast) != (received + 1 == count)) return -3;
            ++received;
        }
        top->clk = 1;
        top->eval();
        context->timeInc(1);
        if (command_taken) {
            command_sent = true;
            top->s_axis_tvalid = 0;
        }
        if (++cycles > uint64_t(count) + kHangCycles) return -1;
    }
    top->final();
    return int64_t(cycles);
}
