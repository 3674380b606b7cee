/*
 * bench_peak.c: the machine's measured double-precision peak on one core, for tools/bench:
 * loops of fused multiply-adds on independent accumulators (so that the loop is bound by FMA
 * throughput, not latency), scalar and at every vector width the compiler's target offers.
 *
 *     bench_peak [SECONDS_PER_KIND]
 *
 * Build: cc -O3 -march=native tools/bench-hosts/bench_peak.c -o bench_peak
 *
 * Each kind runs `acc[i] = acc[i] * a + b` on 12 independent accumulators (more than FMA
 * latency × FMA ports), 2 flops per lane per multiply-add, repeated for about
 * SECONDS_PER_KIND (default 0.3 s), best of 5. Kinds: scalar FMA, AVX2 and AVX-512 FMA (when
 * the target has them), and unfused scalar and SSE2-packed multiply + add (what baseline
 * x86-64 code, Rust's default target, can use). Prints one JSON object with GFLOP/s of each
 * kind and the largest as "peak_gflops".
 */
#define _POSIX_C_SOURCE 200809L
#include <immintrin.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static volatile double sink;

#define ACC 12
#define INNER 1000

/* Scalar FMA (vfmadd...sd): 2 flops per FMA. Returns flops done. */
static double run_scalar(long outer) {
    double acc[ACC];
    const double a = 0.999999999;
    const double b = 1e-9;
    long n;
    int i;
    int k;
    for (i = 0; i < ACC; ++i) {
        acc[i] = 1.0 + i;
    }
    for (n = 0; n < outer; ++n) {
        for (k = 0; k < INNER; ++k) {
#ifdef __FMA__
            for (i = 0; i < ACC; ++i) {
                acc[i] = __builtin_fma(acc[i], a, b);
            }
#else
            for (i = 0; i < ACC; ++i) {
                acc[i] = acc[i] * a + b;
            }
#endif
        }
        __asm__ volatile("" : : : "memory");
    }
    {
        double s = 0.0;
        for (i = 0; i < ACC; ++i) {
            s += acc[i];
        }
        sink = s;
    }
    return 2.0 * ACC * (double)INNER * (double)outer;
}

/*
 * Separate multiply and add, not fused (-ffp-contract=off for these two functions): what
 * code compiled for baseline x86-64 (SSE2, no FMA) such as Rust's default target can
 * reach, scalar (mulsd/addsd) and 2-wide packed (mulpd/addpd). 2 flops per lane per
 * multiply-add.
 */
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
static double run_scalar_nofma(long outer) {
    double x0 = 1.0, x1 = 2.0, x2 = 3.0, x3 = 4.0, x4 = 5.0, x5 = 6.0;
    double x6 = 7.0, x7 = 8.0, x8 = 9.0, x9 = 10.0, x10 = 11.0, x11 = 12.0;
    const double a = 0.999999999;
    const double b = 1e-9;
    long n;
    int k;
    for (n = 0; n < outer; ++n) {
        for (k = 0; k < INNER; ++k) {
            x0 = x0 * a + b; x1 = x1 * a + b; x2 = x2 * a + b; x3 = x3 * a + b;
            x4 = x4 * a + b; x5 = x5 * a + b; x6 = x6 * a + b; x7 = x7 * a + b;
            x8 = x8 * a + b; x9 = x9 * a + b; x10 = x10 * a + b; x11 = x11 * a + b;
        }
        __asm__ volatile("" : "+x"(x0), "+x"(x1), "+x"(x2), "+x"(x3), "+x"(x4), "+x"(x5));
        __asm__ volatile("" : "+x"(x6), "+x"(x7), "+x"(x8), "+x"(x9), "+x"(x10), "+x"(x11));
    }
    sink = x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7 + x8 + x9 + x10 + x11;
    return 2.0 * 12 * (double)INNER * (double)outer;
}

static double run_sse2_nofma(long outer) {
    const __m128d a = _mm_set1_pd(0.999999999);
    const __m128d b = _mm_set1_pd(1e-9);
    __m128d x0 = _mm_set1_pd(1.0), x1 = _mm_set1_pd(2.0), x2 = _mm_set1_pd(3.0);
    __m128d x3 = _mm_set1_pd(4.0), x4 = _mm_set1_pd(5.0), x5 = _mm_set1_pd(6.0);
    __m128d x6 = _mm_set1_pd(7.0), x7 = _mm_set1_pd(8.0), x8 = _mm_set1_pd(9.0);
    __m128d x9 = _mm_set1_pd(10.0), x10 = _mm_set1_pd(11.0), x11 = _mm_set1_pd(12.0);
    long n;
    int k;
#define MA(x) x = _mm_add_pd(_mm_mul_pd(x, a), b)
    for (n = 0; n < outer; ++n) {
        for (k = 0; k < INNER; ++k) {
            MA(x0); MA(x1); MA(x2); MA(x3); MA(x4); MA(x5);
            MA(x6); MA(x7); MA(x8); MA(x9); MA(x10); MA(x11);
        }
        __asm__ volatile("" : "+x"(x0), "+x"(x1), "+x"(x2), "+x"(x3), "+x"(x4), "+x"(x5));
        __asm__ volatile("" : "+x"(x6), "+x"(x7), "+x"(x8), "+x"(x9), "+x"(x10), "+x"(x11));
    }
#undef MA
    {
        double s[2];
        __m128d t = _mm_add_pd(_mm_add_pd(_mm_add_pd(x0, x1), _mm_add_pd(x2, x3)),
                               _mm_add_pd(_mm_add_pd(x4, x5), _mm_add_pd(x6, x7)));
        t = _mm_add_pd(t, _mm_add_pd(_mm_add_pd(x8, x9), _mm_add_pd(x10, x11)));
        _mm_storeu_pd(s, t);
        sink = s[0] + s[1];
    }
    return 2.0 * 2.0 * 12 * (double)INNER * (double)outer;
}
#pragma GCC pop_options

#if defined(__AVX2__) && defined(__FMA__)
/* 12 accumulators as named variables (an array may be kept in memory). */
#define FMA12(F, T)                                                                        \
    do {                                                                                   \
        x0 = F(x0, a, b); x1 = F(x1, a, b); x2 = F(x2, a, b); x3 = F(x3, a, b);             \
        x4 = F(x4, a, b); x5 = F(x5, a, b); x6 = F(x6, a, b); x7 = F(x7, a, b);             \
        x8 = F(x8, a, b); x9 = F(x9, a, b); x10 = F(x10, a, b); x11 = F(x11, a, b);         \
    } while (0)

static double run_avx2(long outer) {
    const __m256d a = _mm256_set1_pd(0.999999999);
    const __m256d b = _mm256_set1_pd(1e-9);
    __m256d x0 = _mm256_set1_pd(1.0), x1 = _mm256_set1_pd(2.0), x2 = _mm256_set1_pd(3.0);
    __m256d x3 = _mm256_set1_pd(4.0), x4 = _mm256_set1_pd(5.0), x5 = _mm256_set1_pd(6.0);
    __m256d x6 = _mm256_set1_pd(7.0), x7 = _mm256_set1_pd(8.0), x8 = _mm256_set1_pd(9.0);
    __m256d x9 = _mm256_set1_pd(10.0), x10 = _mm256_set1_pd(11.0), x11 = _mm256_set1_pd(12.0);
    long n;
    int k;
    for (n = 0; n < outer; ++n) {
        for (k = 0; k < INNER; ++k) {
            FMA12(_mm256_fmadd_pd, __m256d);
        }
        __asm__ volatile("" : "+x"(x0), "+x"(x1), "+x"(x2), "+x"(x3), "+x"(x4), "+x"(x5));
        __asm__ volatile("" : "+x"(x6), "+x"(x7), "+x"(x8), "+x"(x9), "+x"(x10), "+x"(x11));
    }
    {
        double s[4];
        __m256d t = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(x0, x1), _mm256_add_pd(x2, x3)),
                                  _mm256_add_pd(_mm256_add_pd(x4, x5), _mm256_add_pd(x6, x7)));
        t = _mm256_add_pd(t, _mm256_add_pd(_mm256_add_pd(x8, x9), _mm256_add_pd(x10, x11)));
        _mm256_storeu_pd(s, t);
        sink = s[0] + s[1] + s[2] + s[3];
    }
    return 2.0 * 4.0 * 12 * (double)INNER * (double)outer;
}
#endif

#if defined(__AVX512F__)
static double run_avx512(long outer) {
    const __m512d a = _mm512_set1_pd(0.999999999);
    const __m512d b = _mm512_set1_pd(1e-9);
    __m512d x0 = _mm512_set1_pd(1.0), x1 = _mm512_set1_pd(2.0), x2 = _mm512_set1_pd(3.0);
    __m512d x3 = _mm512_set1_pd(4.0), x4 = _mm512_set1_pd(5.0), x5 = _mm512_set1_pd(6.0);
    __m512d x6 = _mm512_set1_pd(7.0), x7 = _mm512_set1_pd(8.0), x8 = _mm512_set1_pd(9.0);
    __m512d x9 = _mm512_set1_pd(10.0), x10 = _mm512_set1_pd(11.0), x11 = _mm512_set1_pd(12.0);
    long n;
    int k;
    for (n = 0; n < outer; ++n) {
        for (k = 0; k < INNER; ++k) {
            FMA12(_mm512_fmadd_pd, __m512d);
        }
        __asm__ volatile("" : "+v"(x0), "+v"(x1), "+v"(x2), "+v"(x3), "+v"(x4), "+v"(x5));
        __asm__ volatile("" : "+v"(x6), "+v"(x7), "+v"(x8), "+v"(x9), "+v"(x10), "+v"(x11));
    }
    {
        __m512d t = _mm512_add_pd(_mm512_add_pd(_mm512_add_pd(x0, x1), _mm512_add_pd(x2, x3)),
                                  _mm512_add_pd(_mm512_add_pd(x4, x5), _mm512_add_pd(x6, x7)));
        t = _mm512_add_pd(t, _mm512_add_pd(_mm512_add_pd(x8, x9), _mm512_add_pd(x10, x11)));
        sink = _mm512_reduce_add_pd(t);
    }
    return 2.0 * 8.0 * 12 * (double)INNER * (double)outer;
}
#endif

/* GFLOP/s of `run`: calibrates the repetition count to ~`seconds`, then best of 5. */
static double measure(double (*run)(long), double seconds) {
    long outer = 1;
    double best = 0.0;
    int r;
    for (;;) {
        double t0 = now();
        run(outer);
        if (now() - t0 > 0.05 || outer > (1L << 40)) {
            double per = (now() - t0) / (double)outer;
            outer = (long)(seconds / per) + 1;
            break;
        }
        outer *= 2;
    }
    for (r = 0; r < 5; ++r) {
        double t0 = now();
        double flops = run(outer);
        double g = flops / (now() - t0) / 1e9;
        if (g > best) {
            best = g;
        }
    }
    return best;
}

int main(int argc, char **argv) {
    double seconds = argc > 1 ? atof(argv[1]) : 0.3;
    double peak;
    double scalar;
    if (seconds <= 0.0) {
        seconds = 0.3;
    }
    scalar = measure(run_scalar, seconds);
    peak = scalar;
    printf("{\"program\": \"bench_peak\", \"accumulators\": %d, \"scalar_fma_gflops\": %.4g",
           ACC, scalar);
    printf(", \"scalar_nofma_gflops\": %.4g", measure(run_scalar_nofma, seconds));
    printf(", \"sse2_nofma_gflops\": %.4g", measure(run_sse2_nofma, seconds));
#if defined(__AVX2__) && defined(__FMA__)
    {
        double g = measure(run_avx2, seconds);
        printf(", \"avx2_fma_gflops\": %.4g", g);
        peak = g > peak ? g : peak;
    }
#endif
#if defined(__AVX512F__)
    {
        double g = measure(run_avx512, seconds);
        printf(", \"avx512_fma_gflops\": %.4g", g);
        peak = g > peak ? g : peak;
    }
#endif
#ifdef __FMA__
    printf(", \"scalar_uses_fma\": true");
#else
    printf(", \"scalar_uses_fma\": false");
#endif
    printf(", \"peak_gflops\": %.4g}\n", peak);
    return 0;
}
