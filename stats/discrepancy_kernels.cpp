// Kernels of scoreboards/discrepancy.py, compiled by g++ on first use and called through ctypes.
//
// l2_star_squared: Warnock's T^2 in O(N log N), summed in double-double arithmetic (T^2 is a
//   difference of O(1) terms, about 1e-8 at N = 2^14 for a net, so plain doubles lose digits).
// star_discrepancy: the exact L-infinity star discrepancy in O(N sqrt N), a sweep over x with
//   the box counts of every y grid value kept in blocks, each block's best box found on the
//   convex hull of its (y, count) points.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <thread>
#include <utility>
#include <vector>

namespace {

// A double-double: the unevaluated sum hi + lo, |lo| <= ulp(hi) / 2 (Dekker 1971, Knuth 4.2.2).
struct DoubleDouble {
    double hi = 0.0;
    double lo = 0.0;
};

DoubleDouble two_sum(double a, double b) {
    const double sum = a + b;
    const double b_part = sum - a;
    return {sum, (a - (sum - b_part)) + (b - b_part)};
}

DoubleDouble quick_two_sum(double a, double b) {  // |a| >= |b|
    const double sum = a + b;
    return {sum, b - (sum - a)};
}

DoubleDouble add(DoubleDouble a, double b) {
    DoubleDouble sum = two_sum(a.hi, b);
    return quick_two_sum(sum.hi, sum.lo + a.lo);
}

DoubleDouble add(DoubleDouble a, DoubleDouble b) {
    DoubleDouble sum = two_sum(a.hi, b.hi);
    DoubleDouble low = two_sum(a.lo, b.lo);
    sum = quick_two_sum(sum.hi, sum.lo + low.hi);
    return quick_two_sum(sum.hi, sum.lo + low.lo);
}

// Exact product of two doubles by Veltkamp splitting (no FMA assumed on the machine).
DoubleDouble two_product(double a, double b) {
    constexpr double kSplitter = 134217729.0;  // 2^27 + 1
    const double a_big = kSplitter * a, b_big = kSplitter * b;
    const double a_hi = a_big - (a_big - a), a_lo = a - a_hi;
    const double b_hi = b_big - (b_big - b), b_lo = b - b_hi;
    const double product = a * b;
    return {product, ((a_hi * b_hi - product) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo};
}

DoubleDouble multiply(DoubleDouble a, double b) {
    DoubleDouble product = two_product(a.hi, b);
    return quick_two_sum(product.hi, product.lo + a.lo * b);
}

DoubleDouble divide(DoubleDouble a, double b) {
    const double first = a.hi / b;
    const DoubleDouble back = two_product(first, b);
    const DoubleDouble rest = add(add(a, -back.hi), -back.lo);
    return quick_two_sum(first, rest.hi / b);
}

// Weights 1 - y in fixed point with 64 fractional bits, each rounded down by less than 2^-64,
// far below what T^2 can resolve (the pair sum's error is below 2^-64 after its division by
// N^2). A Packed holds a count of weights in its top 32 bits and their sum below (up to 2^32
// weights below 1 fit 96 bits), so one 128-bit addition adds a weight and counts it; sums of
// fixed weights are exact. The conversions go through 32-bit and 64-bit parts, which convert
// to and from double in an instruction or two each.
using Packed = unsigned __int128;
constexpr size_t kPrefetchAhead = 16;  // points; 4 to 16 measured alike
constexpr int kCountShift = 96;
constexpr Packed kCountOne = Packed(1) << kCountShift;
constexpr double kTwo32 = 4294967296.0;             // 2^32
constexpr double kTwoMinus32 = 1.0 / kTwo32;        // 2^-32
constexpr double kTwoMinus64 = kTwoMinus32 * kTwoMinus32;

Packed to_fixed(double weight) {  // weight in [0, 1]
    const double scaled = weight * kTwo32;
    const uint64_t high = uint64_t(scaled);
    const uint64_t low = uint64_t((scaled - double(high)) * kTwo32);  // the difference is exact
    return (Packed(high) << 32) + low;
}

uint64_t count_of(Packed value) { return uint64_t(value >> kCountShift); }

Packed weight_of(Packed value) { return value & (kCountOne - 1); }

DoubleDouble from_fixed(Packed value) {  // a weight sum, below 2^96
    const double high = double(uint64_t(value >> 64));             // exact below 2^53
    const double low = double(uint64_t(value)) * kTwoMinus64;      // rounded by < 2^-53
    return two_sum(high, low);
}

// Scratch arrays kept from call to call (per thread): freshly allocated ones come from mmap
// and their page faults cost more here than the sums themselves (measured: 1 ms of 3.6 at
// N = 2^14).
template <typename T, int kSlot>
std::vector<T>& scratch(size_t n) {
    thread_local std::vector<T> buffer;
    buffer.resize(n);
    return buffer;
}

// The order that sorts keys ascending (stable), into order: LSD radix sort on their bits,
// which for non-negative doubles order as the doubles do; a pass whose digit is the same for
// every key is skipped. Twice as fast here as std::sort through an index comparator.
template <int kSlot>
void sorted_order(const double* keys, size_t n, std::vector<uint32_t>& order) {
    constexpr int kDigitBits = 11;
    constexpr size_t kBuckets = size_t(1) << kDigitBits;
    std::vector<uint64_t>& bits = scratch<uint64_t, 2 * kSlot>(n);
    std::vector<uint64_t>& bits_next = scratch<uint64_t, 2 * kSlot + 1>(n);
    std::vector<uint32_t>& order_next = scratch<uint32_t, kSlot>(n);
    order.resize(n);
    for (size_t i = 0; i < n; ++i) {
        std::memcpy(&bits[i], &keys[i], sizeof(double));
        order[i] = uint32_t(i);
    }
    std::vector<size_t> histogram(kBuckets);
    for (int shift = 0; shift < 64; shift += kDigitBits) {
        std::fill(histogram.begin(), histogram.end(), 0);
        for (size_t i = 0; i < n; ++i) ++histogram[(bits[i] >> shift) & (kBuckets - 1)];
        if (n == 0 || histogram[(bits[0] >> shift) & (kBuckets - 1)] == n) continue;
        size_t position = 0;
        for (size_t& bucket : histogram) position += std::exchange(bucket, position);
        for (size_t i = 0; i < n; ++i) {
            const size_t to = histogram[(bits[i] >> shift) & (kBuckets - 1)]++;
            bits_next[to] = bits[i];
            order_next[to] = order[i];
        }
        bits.swap(bits_next);
        order.swap(order_next);
    }
}

}  // namespace

// T^2 = 1/9 - (1 / 2N) sum_i (1 - x_i^2)(1 - y_i^2)
//       + (1 / N^2) sum_i sum_j (1 - max(x_i, x_j))(1 - max(y_i, y_j)).
// Visiting the points in x order, max(x_i, x_j) = x_j for the i already visited, and two
// Fenwick trees over the y ranks of those i give their count below y_j (each adds 1 - y_j)
// and the sum of 1 - y_i above it.
extern "C" double l2_star_squared(const double* x_in, const double* y_in, uint64_t count) {
    const size_t n = count;
    std::vector<uint32_t>& by_x = scratch<uint32_t, 10>(n);
    std::vector<uint32_t>& by_y = scratch<uint32_t, 11>(n);
    sorted_order<0>(x_in, n, by_x);
    sorted_order<1>(y_in, n, by_y);
    std::vector<uint32_t>& y_rank = scratch<uint32_t, 12>(n);
    for (size_t rank = 0; rank < n; ++rank) y_rank[by_y[rank]] = uint32_t(rank);

    // One Fenwick tree over the visited points' y ranks (1-based) whose nodes pack a count and
    // a weight sum into one Packed: a query or an update touches one word per level. The
    // visits are random in the tree and in the inputs, so each is prefetched ahead: the point's
    // rank and coordinates two strides ahead, its leaf nodes one stride ahead (1.6x at N = 2^20).
    std::vector<Packed>& tree = scratch<Packed, 13>(n + 1);
    std::fill(tree.begin(), tree.end(), 0);
    Packed weight_visited = 0;
    DoubleDouble single, pairs;
    for (size_t visited = 0; visited < n; ++visited) {
        if (visited + 2 * kPrefetchAhead < n) {
            const uint32_t farther = by_x[visited + 2 * kPrefetchAhead];
            __builtin_prefetch(&y_rank[farther]);
            __builtin_prefetch(&x_in[farther]);
            __builtin_prefetch(&y_in[farther]);
        }
        if (visited + kPrefetchAhead < n) {
            const uint32_t later = y_rank[by_x[visited + kPrefetchAhead]];
            __builtin_prefetch(&tree[later]);
            __builtin_prefetch(&tree[later + 1]);
        }
        const uint32_t j = by_x[visited];
        const double x = x_in[j], y = y_in[j];
        single = add(single, (1.0 - x * x) * (1.0 - y * y));
        const double x_weight = 1.0 - x, y_weight = 1.0 - y;
        Packed below = 0;
        for (size_t node = y_rank[j]; node > 0; node &= node - 1) below += tree[node];
        const DoubleDouble inner = add(two_product(double(count_of(below)), y_weight),
                                       from_fixed(weight_visited - weight_of(below)));
        pairs = add(pairs, add(multiply(inner, 2.0 * x_weight),
                               two_product(x_weight, y_weight)));  // and the pair (j, j)
        const Packed weight = to_fixed(y_weight);
        weight_visited += weight;
        for (size_t node = y_rank[j] + 1; node <= n; node += node & (~node + 1)) {
            tree[node] += weight + kCountOne;
        }
    }
    const double size = double(n);
    DoubleDouble t_squared = add(divide({1.0, 0.0}, 9.0), divide(single, -2.0 * size));
    t_squared = add(t_squared, divide(divide(pairs, size), size));
    return t_squared.hi + t_squared.lo;
}

namespace {

// Blocks of consecutive y grid values with a box count each; counts change by +1 on suffixes.
// Each block keeps the convex hull of its (y, count) points: for a box [0, a) x [0, b), the
// local discrepancy count / N - a b (closed boxes, upper hull, maximised) or a b - count / N
// (open boxes, lower hull, maximised) is linear in (b, count), so its best b in a block is a
// hull vertex. a only grows during the sweep, so the best vertex moves one way (left on the
// upper hull, right on the lower) and a pointer per block finds it in amortised O(1).
class BlockedCounts {
  public:
    BlockedCounts(const std::vector<double>& grid_y, size_t block_size, bool closed, double n)
        : grid_y_(grid_y), block_size_(block_size), closed_(closed), n_(n),
          count_(grid_y.size(), 0) {
        const size_t blocks = (grid_y.size() + block_size - 1) / block_size;
        lazy_.assign(blocks, 0);
        hull_.resize(blocks);
        pointer_.assign(blocks, 0);
        for (size_t block = 0; block < blocks; ++block) rebuild(block);
    }

    // count[k] += 1 for every k >= first
    void add_suffix(size_t first) {
        if (first >= count_.size()) return;
        const size_t block = first / block_size_;
        const size_t stop = std::min(count_.size(), (block + 1) * block_size_);
        for (size_t k = first; k < stop; ++k) ++count_[k];
        rebuild(block);
        for (size_t later = block + 1; later < lazy_.size(); ++later) ++lazy_[later];
    }

    // max over k of the local discrepancy of the box with corner (a, grid_y[k])
    double best(double a) {
        double best_value = -1.0;
        for (size_t block = 0; block < hull_.size(); ++block) {
            const std::vector<uint32_t>& hull = hull_[block];
            size_t& at = pointer_[block];
            if (closed_) {
                while (at > 0 && value(block, hull[at - 1], a) >= value(block, hull[at], a)) --at;
            } else {
                while (at + 1 < hull.size() &&
                       value(block, hull[at + 1], a) >= value(block, hull[at], a)) ++at;
            }
            best_value = std::max(best_value, value(block, hull[at], a));
        }
        return best_value;
    }

  private:
    // the same floating-point expression as the definition (star_brute_force), so a box's value
    // is the same double here and there
    double value(size_t block, uint32_t k, double a) const {
        const double count = double(count_[k] + lazy_[block]);
        return closed_ ? count / n_ - a * grid_y_[k] : a * grid_y_[k] - count / n_;
    }

    // Andrew's monotone chain over the block's points in y order: the upper hull for closed
    // boxes, the lower for open ones.
    void rebuild(size_t block) {
        std::vector<uint32_t>& hull = hull_[block];
        hull.clear();
        const size_t stop = std::min(count_.size(), (block + 1) * block_size_);
        const double sign = closed_ ? 1.0 : -1.0;
        for (size_t k = block * block_size_; k < stop; ++k) {
            while (hull.size() >= 2) {
                const uint32_t p = hull[hull.size() - 2], q = hull.back();
                const double turn =
                    (grid_y_[q] - grid_y_[p]) * (double(count_[k]) - double(count_[p])) -
                    (double(count_[q]) - double(count_[p])) * (grid_y_[k] - grid_y_[p]);
                if (sign * turn < 0.0) break;  // q stays: a strict turn the hull's way
                hull.pop_back();
            }
            hull.push_back(uint32_t(k));
        }
        pointer_[block] = closed_ ? hull.size() - 1 : 0;
    }

    const std::vector<double>& grid_y_;
    const size_t block_size_;
    const bool closed_;
    const double n_;
    std::vector<int64_t> count_;  // excluding the block's lazy part
    std::vector<int64_t> lazy_;
    std::vector<std::vector<uint32_t>> hull_;
    std::vector<size_t> pointer_;
};

}  // namespace

// sup over boxes [0, a) x [0, b) of |#points inside / N - a b|: for a, b on the grid of point
// coordinates plus 1, open boxes (x < a, y < b) for a b - count / N and closed ones (x <= a,
// y <= b) for count / N - a b. Sweeping a up the x grid, before the points at x = a are added
// the counts are the open boxes' (y < b) and after, the closed ones' (y <= b).
extern "C" double star_discrepancy(const double* x_in, const double* y_in, uint64_t count) {
    const size_t n = count;
    std::vector<double> grid_x(x_in, x_in + n), grid_y(y_in, y_in + n);
    for (std::vector<double>* grid : {&grid_x, &grid_y}) {
        std::sort(grid->begin(), grid->end());
        grid->erase(std::unique(grid->begin(), grid->end()), grid->end());
        if (grid->empty() || grid->back() < 1.0) grid->push_back(1.0);
    }
    std::vector<uint32_t> order(n);
    for (size_t i = 0; i < n; ++i) order[i] = uint32_t(i);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return x_in[a] < x_in[b]; });

    const size_t block_size = std::max<size_t>(16, size_t(std::sqrt(double(grid_y.size()))));
    // The open boxes' sweep (counts #{added, y < grid_y[k]}, read before the points at x = a
    // are added) and the closed boxes' (#{added, y <= grid_y[k]}, read after) share nothing but
    // the inputs: the open one runs on a second thread (2.1x at N = 2^18 on two cores).
    auto sweep = [&](bool closed_boxes) {
        BlockedCounts counts(grid_y, block_size, closed_boxes, double(n));
        double worst = 0.0;
        size_t next = 0;
        for (const double a : grid_x) {
            if (!closed_boxes) worst = std::max(worst, counts.best(a));
            for (; next < n && x_in[order[next]] == a; ++next) {
                const size_t k =
                    std::lower_bound(grid_y.begin(), grid_y.end(), y_in[order[next]]) -
                    grid_y.begin();
                counts.add_suffix(closed_boxes ? k : k + 1);
            }
            if (closed_boxes) worst = std::max(worst, counts.best(a));
        }
        return worst;
    };
    double open_worst = 0.0;
    std::thread open_sweep([&] { open_worst = sweep(false); });
    const double closed_worst = sweep(true);
    open_sweep.join();
    return std::max(open_worst, closed_worst);
}
