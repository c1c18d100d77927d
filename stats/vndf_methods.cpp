// GGX microfacet sampling methods (isotropic alpha) in float and in double, compiled by g++ on
// first use and called through ctypes by stats/methods.py, so that float32 is real float32
// arithmetic (x86-64 SSE, no excess precision, no fused multiply-add) and not numpy upcasting.
// Each method maps (u0, u1, alpha, wi) to a microfacet normal m and the density it claims for
// m (per solid angle of m); the formulas are ALGORITHMS.md section 3, the same as the float64
// numpy references of stats/golden.py:
//   walter2007           NDF sampling, density D(m) cos theta_m
//   heitz2018            VNDF by a warped disk (Heitz's U1 is u0 here and U2 is u1)
//   dupuy_benyoub2023    VNDF by spherical caps (u0 the azimuth, u1 the cap height)
//   eto_tokuyoshi2023    bounded VNDF: the caps with z in (-k ws_z, 1]
// The inputs arrive as doubles and are rounded to the method's type first, as a float32
// renderer holds them (u = 1 - 2^-32 rounds to 1.0f there).
#include <cmath>
#include <cstdint>

namespace {

template <typename T>
struct Vec3 {
    T x, y, z;
};

template <typename T>
T length(Vec3<T> v) {
    return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
}

template <typename T>
Vec3<T> normalize(Vec3<T> v) {
    const T norm = length(v);
    return {v.x / norm, v.y / norm, v.z / norm};
}

template <typename T>
Vec3<T> stretch(Vec3<T> v, T alpha) {
    return {alpha * v.x, alpha * v.y, v.z};
}

template <typename T>
T dot(Vec3<T> a, Vec3<T> b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

template <typename T>
constexpr T kPi = T(3.14159265358979323846);

template <typename T>
struct Sample {
    Vec3<T> m;
    T pdf;
};

// D(m) = 1 / (pi a^2 (m_x^2 / a^2 + m_y^2 / a^2 + m_z^2)^2), 0 below the horizon
template <typename T>
T ggx_d(Vec3<T> m, T alpha) {
    if (!(m.z > T(0))) {
        return T(0);
    }
    const T a2 = alpha * alpha;
    const T t = (m.x * m.x + m.y * m.y) / a2 + m.z * m.z;
    return T(1) / (kPi<T> * a2 * t * t);
}

// 2 max(0, wi.m) D(m) / (k wi_z + |(a wi_x, a wi_y, wi_z)|): the VNDF density in its stable
// form (k = 1) and the bounded one's
template <typename T>
T visible_pdf(Vec3<T> m, T alpha, Vec3<T> wi, T k) {
    const T cos_wi_m = std::fmax(T(0), dot(wi, m));
    return T(2) * cos_wi_m * ggx_d(m, alpha) / (k * wi.z + length(stretch(wi, alpha)));
}

template <typename T>
Sample<T> walter2007(T u0, T u1, T alpha, Vec3<T>) {
    const T tan_sq = alpha * alpha * u1 / (T(1) - u1);
    const T cos_theta = T(1) / std::sqrt(T(1) + tan_sq);
    const T sin_theta = std::sqrt(std::fmax(T(0), T(1) - cos_theta * cos_theta));
    const T phi = T(2) * kPi<T> * u0;
    const Vec3<T> m{sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
    return {m, ggx_d(m, alpha) * std::fmax(T(0), m.z)};
}

template <typename T>
Sample<T> heitz2018(T u0, T u1, T alpha, Vec3<T> wi) {
    const Vec3<T> vh = normalize(stretch(wi, alpha));
    const T len_sq = vh.x * vh.x + vh.y * vh.y;
    // the frame around vh; at normal incidence the tangent is arbitrary: (1, 0, 0)
    Vec3<T> t1{T(1), T(0), T(0)};
    if (len_sq > T(0)) {
        const T inv = T(1) / std::sqrt(len_sq);
        t1 = {-vh.y * inv, vh.x * inv, T(0)};
    }
    const Vec3<T> t2{vh.y * t1.z - vh.z * t1.y, vh.z * t1.x - vh.x * t1.z,
                     vh.x * t1.y - vh.y * t1.x};
    const T r = std::sqrt(u0);
    const T phi = T(2) * kPi<T> * u1;
    const T p1 = r * std::cos(phi);
    const T blend = T(0.5) * (T(1) + vh.z);
    const T p2 = (T(1) - blend) * std::sqrt(T(1) - p1 * p1) + blend * (r * std::sin(phi));
    const T up = std::sqrt(std::fmax(T(0), T(1) - p1 * p1 - p2 * p2));
    const Vec3<T> nh{p1 * t1.x + p2 * t2.x + up * vh.x, p1 * t1.y + p2 * t2.y + up * vh.y,
                     p1 * t1.z + p2 * t2.z + up * vh.z};
    const Vec3<T> m = normalize(Vec3<T>{alpha * nh.x, alpha * nh.y, std::fmax(T(0), nh.z)});
    return {m, visible_pdf(m, alpha, wi, T(1))};
}

// the caps method with the cap's lower end at -lower_scale ws_z (1: the whole cap)
template <typename T>
Vec3<T> cap_normal(T u0, T u1, T alpha, Vec3<T> wi, T lower_scale) {
    const Vec3<T> ws = normalize(stretch(wi, alpha));
    const T lower = lower_scale * ws.z;
    const T phi = T(2) * kPi<T> * u0;
    const T z = (T(1) - u1) * (T(1) + lower) - lower;
    const T s = std::sqrt(std::fmin(T(1), std::fmax(T(0), T(1) - z * z)));
    const Vec3<T> h{s * std::cos(phi) + ws.x, s * std::sin(phi) + ws.y, z + ws.z};
    return normalize(stretch(h, alpha));
}

template <typename T>
Sample<T> dupuy_benyoub2023(T u0, T u1, T alpha, Vec3<T> wi) {
    const Vec3<T> m = cap_normal(u0, u1, alpha, wi, T(1));
    return {m, visible_pdf(m, alpha, wi, T(1))};
}

// k = (1 - a'^2) s'^2 / (s'^2 + a'^2 wi_z^2), s' = 1 + |wi_xy|, a' = clamp(a, 0, 1); the whole
// cap (k = 1) for a view at or below the horizon
template <typename T>
T bounded_k(T alpha, Vec3<T> wi) {
    if (!(wi.z > T(0))) {
        return T(1);
    }
    const T a = std::fmin(T(1), std::fmax(T(0), alpha));
    const T s = T(1) + std::hypot(wi.x, wi.y);
    return (T(1) - a * a) * s * s / (s * s + a * a * wi.z * wi.z);
}

template <typename T>
Sample<T> eto_tokuyoshi2023(T u0, T u1, T alpha, Vec3<T> wi) {
    const T k = bounded_k(alpha, wi);
    const Vec3<T> m = cap_normal(u0, u1, alpha, wi, k);
    return {m, visible_pdf(m, alpha, wi, k)};
}

template <typename T>
using Method = Sample<T> (*)(T, T, T, Vec3<T>);

struct Named {
    const char* name;
    Method<float> single;
    Method<double> twice;
};

const Named kMethods[] = {
    {"walter2007", walter2007<float>, walter2007<double>},
    {"heitz2018", heitz2018<float>, heitz2018<double>},
    {"dupuy_benyoub2023", dupuy_benyoub2023<float>, dupuy_benyoub2023<double>},
    {"eto_tokuyoshi2023", eto_tokuyoshi2023<float>, eto_tokuyoshi2023<double>},
};
constexpr int kMethodCount = sizeof(kMethods) / sizeof(kMethods[0]);

template <typename T>
void sample_all(Method<T> method, std::uint64_t n, const double* u0, const double* u1,
                const double* alpha, const double* wi, double* m, double* pdf) {
    for (std::uint64_t i = 0; i < n; ++i) {
        const Vec3<T> view{T(wi[3 * i]), T(wi[3 * i + 1]), T(wi[3 * i + 2])};
        const Sample<T> sample = method(T(u0[i]), T(u1[i]), T(alpha[i]), view);
        m[3 * i] = sample.m.x;
        m[3 * i + 1] = sample.m.y;
        m[3 * i + 2] = sample.m.z;
        pdf[i] = sample.pdf;
    }
}

}  // namespace

extern "C" {

int vndf_method_count() { return kMethodCount; }

const char* vndf_method_name(int method) {
    return method >= 0 && method < kMethodCount ? kMethods[method].name : nullptr;
}

// m: n x 3 row-major like wi; single: 1 for float, 0 for double; returns -1 for an unknown
// method, 0 otherwise
int vndf_sample(int method, int single, std::uint64_t n, const double* u0, const double* u1,
                const double* alpha, const double* wi, double* m, double* pdf) {
    if (method < 0 || method >= kMethodCount) {
        return -1;
    }
    if (single) {
        sample_all(kMethods[method].single, n, u0, u1, alpha, wi, m, pdf);
    } else {
        sample_all(kMethods[method].twice, n, u0, u1, alpha, wi, m, pdf);
    }
    return 0;
}

}  // extern "C"
