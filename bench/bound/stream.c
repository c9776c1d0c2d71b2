/* ----------------------------------------------------------------------
   granwave bench/bound/stream.c: what one core of this machine
   can move and compute, as a bound for the pair loop.

     gcc -O2 -march=native -o stream stream.c -lm    (bench/bound/run.sh does it)
     ./stream [log2 of the STREAM array length, default 25] > stream.json

   Single thread.  Prints one JSON object:
   - cpu: vendor, brand, caches from CPUID (lscpu in this VM reports none);
   - clock: the core clock, from a chain of dependent integer adds (1 cycle
     each), and the peak: independent FMA chains (256-bit, and 512-bit where
     the compiler targets AVX-512), vdivpd and vsqrtpd throughput (256-bit);
   - stream: copy, scale, add, triad (McCalpin's kernels and byte counts: a
     write counts once, write-allocate reads are not counted) over 3 arrays of
     2^25 doubles (768 MiB, far beyond the last-level cache), best of 10; a
     read-only sum over one array;
   - sweep: triad and sum against the working set (16 KiB .. 768 MiB), best of
     5, to see L1, L2, L3 and DRAM;
   - gather: sum of x[idx[k]] over 3-vectors of doubles (the pair loop's
     x_j / v_j / omega_j gathers), idx random or the same indices sorted, from
     arrays in L2, in L3 and in DRAM; and the scatter f[idx[k]] -= ... (the
     f_j / torque_j scatters).
------------------------------------------------------------------------- */
#define _GNU_SOURCE
#include <cpuid.h>
#include <immintrin.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void *xalloc(size_t bytes)
{
  void *p = NULL;
  if (posix_memalign(&p, 4096, bytes ? bytes : 64)) {
    fprintf(stderr, "stream: cannot allocate %zu bytes\n", bytes);
    exit(1);
  }
  return p;
}

/* xorshift64*: reproducible random indices */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint64_t rng(void)
{
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return rng_state * 2685821657736338717ull;
}

static volatile double sink;    /* results go here, so that no loop is dropped */

/* ---------------- CPUID ---------------- */

static void print_cpu(void)
{
  unsigned a, b, c, d;
  char vendor[13] = {0}, brand[49] = {0};
  __cpuid(0, a, b, c, d);
  memcpy(vendor, &b, 4);
  memcpy(vendor + 4, &d, 4);
  memcpy(vendor + 8, &c, 4);
  unsigned maxext = __get_cpuid_max(0x80000000u, NULL);
  if (maxext >= 0x80000004u)
    for (unsigned l = 0; l < 3; l++) {
      __cpuid(0x80000002u + l, a, b, c, d);
      memcpy(brand + 16 * l, &a, 4);
      memcpy(brand + 16 * l + 4, &b, 4);
      memcpy(brand + 16 * l + 8, &c, 4);
      memcpy(brand + 16 * l + 12, &d, 4);
    }
  __cpuid(1, a, b, c, d);
  unsigned family = (a >> 8) & 0xf, model = (a >> 4) & 0xf;
  if (family == 0xf) family += (a >> 20) & 0xff;
  if (family >= 6) model += ((a >> 16) & 0xf) << 4;
  printf("\"cpu\": {\"vendor\": \"%s\", \"brand\": \"%s\", \"family\": %u, \"model\": %u, \"caches\": [",
         vendor, brand, family, model);
  /* deterministic cache parameters: AMD leaf 0x8000001D, Intel leaf 4 (same layout) */
  unsigned leaf = strcmp(vendor, "AuthenticAMD") == 0 ? 0x8000001Du : 4u;
  int first = 1;
  for (unsigned i = 0; i < 16; i++) {
    __cpuid_count(leaf, i, a, b, c, d);
    unsigned type = a & 0x1f;
    if (type == 0) break;
    unsigned level = (a >> 5) & 7, sharing = ((a >> 14) & 0xfff) + 1;
    unsigned line = (b & 0xfff) + 1, parts = ((b >> 12) & 0x3ff) + 1, ways = ((b >> 22) & 0x3ff) + 1;
    unsigned long sets = (unsigned long) c + 1;
    unsigned long size = (unsigned long) ways * parts * line * sets;
    const char *tn = type == 1 ? "data" : type == 2 ? "instruction" : "unified";
    printf("%s{\"level\": %u, \"type\": \"%s\", \"bytes\": %lu, \"ways\": %u, \"line\": %u, "
           "\"shared_by_threads\": %u}",
           first ? "" : ", ", level, tn, size, ways, line, sharing);
    first = 0;
  }
  if (first && strcmp(vendor, "AuthenticAMD") == 0 && maxext >= 0x80000006u) {
    /* the VM hides leaf 0x8000001D: the legacy AMD leaves (L3 as the hypervisor reports it) */
    unsigned c5, d5, c6, d6;
    __cpuid(0x80000005u, a, b, c5, d5);
    __cpuid(0x80000006u, a, b, c6, d6);
    printf("{\"level\": 1, \"type\": \"data\", \"bytes\": %u, \"ways\": %u, \"line\": %u, \"leaf\": \"0x80000005\"}, ",
           (c5 >> 24) * 1024u, (c5 >> 16) & 0xff, c5 & 0xff);
    printf("{\"level\": 1, \"type\": \"instruction\", \"bytes\": %u, \"ways\": %u, \"line\": %u, \"leaf\": \"0x80000005\"}, ",
           (d5 >> 24) * 1024u, (d5 >> 16) & 0xff, d5 & 0xff);
    printf("{\"level\": 2, \"type\": \"unified\", \"bytes\": %u, \"line\": %u, \"leaf\": \"0x80000006\"}, ",
           (c6 >> 16) * 1024u, c6 & 0xff);
    printf("{\"level\": 3, \"type\": \"unified\", \"bytes\": %lu, \"line\": %u, \"leaf\": \"0x80000006\", "
           "\"note\": \"as the hypervisor reports it (whole socket or bogus); see the sweep\"}",
           (unsigned long) (d6 >> 18) * 512ul * 1024ul, d6 & 0xff);
  }
  printf("]},\n");
}

/* ---------------- clock and peak ---------------- */

/* cycles of a chain of dependent adds: 1 cycle each on every x86 core */
static double clock_ghz(void)
{
  const long iters = 2000000;    /* x 64 adds = 128 M cycles */
  double best = 1e30;
  for (int rep = 0; rep < 10; rep++) {
    uint64_t r = 0;
    const double t0 = now();
    for (long n = 0; n < iters; n++) {
      __asm__ volatile(
          ".rept 64\n\t"
          "add $1, %0\n\t"
          ".endr"
          : "+r"(r));
    }
    const double t = now() - t0;
    if (t < best) best = t;
    sink = (double) r;
  }
  return 64.0 * iters / best * 1e-9;
}

/* FMA throughput: 12 independent accumulators in registers (named, so that
   -O2 keeps them there), each a = a * m + s */
#define FMA_CHAINS(T, SET1, FMA, ASMREG, LANES, NAME)                                        \
  static double NAME(void)                                                                   \
  {                                                                                          \
    const long iters = 4000000;                                                              \
    const T m = SET1(0.999999), s = SET1(1e-7);                                              \
    double best = 1e30, check = 0.0;                                                         \
    for (int rep = 0; rep < 5; rep++) {                                                      \
      T a0 = SET1(1.0), a1 = SET1(2.0), a2 = SET1(3.0), a3 = SET1(4.0), a4 = SET1(5.0);      \
      T a5 = SET1(6.0), a6 = SET1(7.0), a7 = SET1(8.0), a8 = SET1(9.0), a9 = SET1(10.0);     \
      T a10 = SET1(11.0), a11 = SET1(12.0);                                                  \
      const double t0 = now();                                                               \
      for (long n = 0; n < iters; n++) {                                                     \
        a0 = FMA(a0, m, s); a1 = FMA(a1, m, s); a2 = FMA(a2, m, s); a3 = FMA(a3, m, s);      \
        a4 = FMA(a4, m, s); a5 = FMA(a5, m, s); a6 = FMA(a6, m, s); a7 = FMA(a7, m, s);      \
        a8 = FMA(a8, m, s); a9 = FMA(a9, m, s); a10 = FMA(a10, m, s); a11 = FMA(a11, m, s);  \
        __asm__ volatile("" : ASMREG(a0), ASMREG(a1), ASMREG(a2), ASMREG(a3), ASMREG(a4),    \
                         ASMREG(a5), ASMREG(a6), ASMREG(a7), ASMREG(a8), ASMREG(a9),         \
                         ASMREG(a10), ASMREG(a11));                                          \
      }                                                                                      \
      const double t = now() - t0;                                                           \
      if (t < best) best = t;                                                                \
      double tmp[LANES];                                                                     \
      memcpy(tmp, &a0, sizeof tmp);                                                          \
      check += tmp[0];                                                                       \
      memcpy(tmp, &a11, sizeof tmp);                                                         \
      check += tmp[0];                                                                       \
    }                                                                                        \
    sink = check;                                                                            \
    return (double) iters * 12 * LANES * 2 / best * 1e-9;                                    \
  }
#define REG_X(v) "+x"(v)
#define REG_V(v) "+v"(v)
FMA_CHAINS(__m256d, _mm256_set1_pd, _mm256_fmadd_pd, REG_X, 4, fma256_gflops)
#ifdef __AVX512F__
FMA_CHAINS(__m512d, _mm512_set1_pd, _mm512_fmadd_pd, REG_V, 8, fma512_gflops)
#endif

/* ns per double of vdivpd / vsqrtpd (256-bit), 8 independent chains */
static double divsqrt256_ns(int sqrt_not_div)
{
  const long iters = 1000000;
  __m256d x[8];
  const __m256d dd = _mm256_set1_pd(1.0000001);
  double best = 1e30;
  for (int rep = 0; rep < 5; rep++) {
    for (int k = 0; k < 8; k++) x[k] = _mm256_set1_pd(2.0 + k);
    const double t0 = now();
    for (long n = 0; n < iters; n++) {
      if (sqrt_not_div)
        for (int k = 0; k < 8; k++) x[k] = _mm256_sqrt_pd(x[k]);
      else
        for (int k = 0; k < 8; k++) x[k] = _mm256_div_pd(x[k], dd);
      __asm__ volatile("" : "+x"(x[0]), "+x"(x[1]), "+x"(x[2]), "+x"(x[3]), "+x"(x[4]), "+x"(x[5]),
                       "+x"(x[6]), "+x"(x[7]));
    }
    const double t = now() - t0;
    if (t < best) best = t;
    double tmp[4];
    _mm256_storeu_pd(tmp, x[3]);
    sink = tmp[0];
  }
  return best / (iters * 8.0 * 4.0) * 1e9;
}

/* ---------------- STREAM ---------------- */

static double best_of(int reps, double (*f)(void *), void *arg)
{
  double best = 1e30;
  for (int r = 0; r < reps; r++) {
    const double t = f(arg);
    if (t < best) best = t;
  }
  return best;
}

struct arrays {
  double *a, *b, *c;
  long n;
  int inner;    /* passes per timing (small arrays: enough work to time) */
};

static double k_copy(void *p)
{
  struct arrays *s = p;
  double *restrict a = s->a, *restrict c = s->c;
  const double t0 = now();
  for (int r = 0; r < s->inner; r++) {
    for (long i = 0; i < s->n; i++) c[i] = a[i];
    __asm__ volatile("" ::: "memory");
  }
  return (now() - t0) / s->inner;
}
static double k_scale(void *p)
{
  struct arrays *s = p;
  double *restrict b = s->b, *restrict c = s->c;
  const double q = 3.0;
  const double t0 = now();
  for (int r = 0; r < s->inner; r++) {
    for (long i = 0; i < s->n; i++) b[i] = q * c[i];
    __asm__ volatile("" ::: "memory");
  }
  return (now() - t0) / s->inner;
}
static double k_add(void *p)
{
  struct arrays *s = p;
  double *restrict a = s->a, *restrict b = s->b, *restrict c = s->c;
  const double t0 = now();
  for (int r = 0; r < s->inner; r++) {
    for (long i = 0; i < s->n; i++) c[i] = a[i] + b[i];
    __asm__ volatile("" ::: "memory");
  }
  return (now() - t0) / s->inner;
}
static double k_triad(void *p)
{
  struct arrays *s = p;
  double *restrict a = s->a, *restrict b = s->b, *restrict c = s->c;
  const double q = 3.0;
  const double t0 = now();
  for (int r = 0; r < s->inner; r++) {
    for (long i = 0; i < s->n; i++) a[i] = b[i] + q * c[i];
    __asm__ volatile("" ::: "memory");
  }
  return (now() - t0) / s->inner;
}
/* read-only: 8 partial sums (no -ffast-math: the compiler keeps the order) */
static double k_sum(void *p)
{
  struct arrays *s = p;
  const double *restrict a = s->a;
  double total = 0.0;
  const double t0 = now();
  for (int r = 0; r < s->inner; r++) {
    double q[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    for (long i = 0; i + 8 <= s->n; i += 8)
      for (int m = 0; m < 8; m++) q[m] += a[i + m];
    total += q[0] + q[1] + q[2] + q[3] + q[4] + q[5] + q[6] + q[7];
    __asm__ volatile("" ::: "memory");
  }
  const double t = (now() - t0) / s->inner;
  sink = total;
  return t;
}

static void stream_main(int log2n)
{
  struct arrays s;
  s.n = 1L << log2n;
  s.inner = 1;
  s.a = xalloc(s.n * sizeof(double));
  s.b = xalloc(s.n * sizeof(double));
  s.c = xalloc(s.n * sizeof(double));
  for (long i = 0; i < s.n; i++) {
    s.a[i] = 1.0;
    s.b[i] = 2.0;
    s.c[i] = 0.0;
  }
  const int reps = 10;
  const double n = (double) s.n;
  const double tc = best_of(reps, k_copy, &s), tsc = best_of(reps, k_scale, &s);
  const double ta = best_of(reps, k_add, &s), tt = best_of(reps, k_triad, &s);
  const double ts = best_of(reps, k_sum, &s);
  printf("\"stream\": {\"n\": %ld, \"array_bytes\": %ld, \"repeats\": %d, \"best\": true, "
         "\"GBps\": {\"copy\": %.3f, \"scale\": %.3f, \"add\": %.3f, \"triad\": %.3f, \"sum\": %.3f}, "
         "\"bytes_per_element\": {\"copy\": 16, \"scale\": 16, \"add\": 24, \"triad\": 24, \"sum\": 8}, "
         "\"seconds\": {\"copy\": %.6f, \"scale\": %.6f, \"add\": %.6f, \"triad\": %.6f, \"sum\": %.6f}},\n",
         s.n, s.n * 8L, reps, 16 * n / tc * 1e-9, 16 * n / tsc * 1e-9, 24 * n / ta * 1e-9,
         24 * n / tt * 1e-9, 8 * n / ts * 1e-9, tc, tsc, ta, tt, ts);

  /* the sweep: working set = 3 arrays (triad) or 1 array (sum) */
  printf("\"sweep\": [");
  int first = 1;
  for (long ws = 16L << 10; ws <= 3 * s.n * 8L; ws *= 2) {
    struct arrays w = s;
    w.n = ws / 24;
    w.n -= w.n % 8;
    w.inner = (int) (1 + (64L << 20) / ws);    /* >= 64 MiB moved per timing */
    const double t3 = best_of(5, k_triad, &w);
    struct arrays r1 = s;
    r1.n = ws / 8;
    r1.n -= r1.n % 8;
    if (r1.n > s.n) r1.n = s.n;
    r1.inner = w.inner;
    const double t1 = best_of(5, k_sum, &r1);
    printf("%s{\"working_set_bytes\": %ld, \"triad_GBps\": %.3f, \"sum_bytes\": %ld, \"sum_GBps\": %.3f}",
           first ? "" : ", ", ws, 24.0 * w.n / t3 * 1e-9, 8L * r1.n, 8.0 * r1.n / t1 * 1e-9);
    first = 0;
    fflush(stdout);
  }
  printf("],\n");
  free(s.a);
  free(s.b);
  free(s.c);
}

/* ---------------- gathers and scatters ---------------- */

typedef struct {
  double x, y, z;
} vec3;

struct gather {
  vec3 *x;
  const int *idx;
  long k;
};

static double k_gather(void *p)
{
  struct gather *g = p;
  const vec3 *restrict x = g->x;
  const int *restrict idx = g->idx;
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0, s4 = 0, s5 = 0;
  const double t0 = now();
  long k = 0;
  for (; k + 2 <= g->k; k += 2) {
    const vec3 u = x[idx[k]], w = x[idx[k + 1]];
    s0 += u.x;
    s1 += u.y;
    s2 += u.z;
    s3 += w.x;
    s4 += w.y;
    s5 += w.z;
  }
  const double t = now() - t0;
  sink = s0 + s1 + s2 + s3 + s4 + s5;
  return t;
}

static double k_scatter(void *p)
{
  struct gather *g = p;
  vec3 *restrict x = g->x;
  const int *restrict idx = g->idx;
  const double t0 = now();
  for (long k = 0; k < g->k; k++) {
    vec3 *q = &x[idx[k]];
    q->x -= 1e-9;
    q->y -= 2e-9;
    q->z -= 3e-9;
  }
  const double t = now() - t0;
  sink = x[idx[0]].x;
  return t;
}

/* idx: m random indices in [0, m) (with repeats, as a neighbour list has), or
   the same indices in ascending order (a neighbour list of spatially sorted
   atoms walks memory forwards); passes over it so that each timing is long */
struct gather_passes {
  struct gather g;
  int passes;
  double (*kernel)(void *);
};
static double k_passes(void *p)
{
  struct gather_passes *q = p;
  double t = 0.0;
  for (int r = 0; r < q->passes; r++) t += q->kernel(&q->g);
  return t / q->passes;
}

static void gather_case(const char *name, long m, int first)
{
  vec3 *x = xalloc(m * sizeof(vec3));
  int *rnd = xalloc(m * sizeof(int)), *srt = xalloc(m * sizeof(int));
  int *count = calloc(m, sizeof(int));
  for (long i = 0; i < m; i++) x[i] = (vec3){1.0 + i, 2.0, 3.0};
  for (long i = 0; i < m; i++) {
    rnd[i] = (int) (rng() % (uint64_t) m);
    count[rnd[i]]++;
  }
  for (long i = 0, o = 0; i < m; i++)
    for (int c = 0; c < count[i]; c++) srt[o++] = (int) i;
  const int passes = (int) (1 + (8L << 20) / m);
  struct gather_passes gr = {{x, rnd, m}, passes, k_gather}, gs = {{x, srt, m}, passes, k_gather};
  const int reps = 5;
  k_passes(&gs);    /* warm */
  const double tgs = best_of(reps, k_passes, &gs), tgr = best_of(reps, k_passes, &gr);
  gr.kernel = gs.kernel = k_scatter;
  const double tss = best_of(reps, k_passes, &gs), tsr = best_of(reps, k_passes, &gr);
  printf("%s{\"case\": \"%s\", \"elements\": %ld, \"element_bytes\": 24, \"array_bytes\": %ld, \"indices\": %ld, "
         "\"gather_ns\": {\"sorted\": %.4f, \"random\": %.4f}, \"scatter_ns\": {\"sorted\": %.4f, \"random\": %.4f}}",
         first ? "" : ", ", name, m, m * 24L, m, tgs / m * 1e9, tgr / m * 1e9, tss / m * 1e9, tsr / m * 1e9);
  fflush(stdout);
  free(x);
  free(rnd);
  free(srt);
  free(count);
}

int main(int argc, char **argv)
{
  const int log2n = argc > 1 ? atoi(argv[1]) : 25;
  const double t0 = now();
  printf("{\n");
  print_cpu();
  const double ghz = clock_ghz();
  const double f256 = fma256_gflops();
#ifdef __AVX512F__
  const double f512 = fma512_gflops();
#else
  const double f512 = 0.0;
#endif
  const double tdiv = divsqrt256_ns(0), tsqrt = divsqrt256_ns(1);
  printf("\"core\": {\"clock_GHz\": %.4f, \"fma256_GFlops\": %.3f, \"fma256_flops_per_cycle\": %.3f, "
         "\"fma512_GFlops\": %.3f, \"fma512_flops_per_cycle\": %.3f, "
         "\"vdivpd256_ns_per_double\": %.5f, \"vdivpd256_cycles_per_instruction\": %.3f, "
         "\"vsqrtpd256_ns_per_double\": %.5f, \"vsqrtpd256_cycles_per_instruction\": %.3f},\n",
         ghz, f256, f256 / ghz, f512, f512 / ghz, tdiv, tdiv * 4 * ghz, tsqrt, tsqrt * 4 * ghz);
  fflush(stdout);
  stream_main(log2n);
  printf("\"gather\": [");
  gather_case("L2 (96 KiB)", 1L << 12, 1);
  gather_case("L3 (6 MiB)", 1L << 18, 0);
  gather_case("DRAM (384 MiB)", 1L << 24, 0);
  printf("],\n");
  printf("\"seconds\": %.2f\n}\n", now() - t0);
  return 0;
}
