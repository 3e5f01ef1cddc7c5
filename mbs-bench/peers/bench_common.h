/* Shared by the peer benchmark programs of mbs-bench (mujoco_bench.c, pinocchio_bench.cpp):
 * reading the seeded states written by mbs-bench, and the median-of-batches timing.
 *
 * States file (text, written by mbs_bench::external): first line `dofs count`, then one line
 * per state with `dofs` joint angles (rad) followed by `dofs` joint rates (rad/s), each
 * printed with enough digits to round-trip exactly.
 *
 * Output (stdout, read by mbs_bench::external): `dofs N`, then for each of the first
 * `check` states `M <state> <N*N row-major values>` and `bias <state> <N values>` (%.17g),
 * then `ns_per_eval <median>` and `checksum <sum>`. Errors go to stderr with exit code 1. */
#ifndef MBS_BENCH_COMMON_H
#define MBS_BENCH_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef struct {
  int dofs;
  int count;
  double *y;  /* count * dofs */
  double *yd; /* count * dofs */
} bench_states;

static int bench_read_states(const char *path, bench_states *s) {
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "cannot open states file %s\n", path);
    return 0;
  }
  if (fscanf(f, "%d %d", &s->dofs, &s->count) != 2 || s->dofs < 1 || s->count < 1) {
    fprintf(stderr, "bad header in %s\n", path);
    fclose(f);
    return 0;
  }
  s->y = (double *)malloc(sizeof(double) * (size_t)s->dofs * (size_t)s->count);
  s->yd = (double *)malloc(sizeof(double) * (size_t)s->dofs * (size_t)s->count);
  for (int k = 0; k < s->count; k++) {
    for (int i = 0; i < s->dofs; i++) {
      if (fscanf(f, "%lf", &s->y[k * s->dofs + i]) != 1) goto bad;
    }
    for (int i = 0; i < s->dofs; i++) {
      if (fscanf(f, "%lf", &s->yd[k * s->dofs + i]) != 1) goto bad;
    }
  }
  fclose(f);
  return 1;
bad:
  fprintf(stderr, "truncated states file %s\n", path);
  fclose(f);
  return 0;
}

static double bench_now_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int bench_compare(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* Median over `rounds` batches (after one warm-up batch) of the ns per call of `eval(ctx, k)`,
 * each batch about `batch_ms` long; `eval` returns a checksum that is accumulated. */
static double bench_median_ns(double (*eval)(void *, int), void *ctx, int count, int rounds,
                              double batch_ms, double *checksum) {
  long calls = 1;
  for (;;) {
    double t0 = bench_now_ns();
    for (long i = 0; i < calls; i++) *checksum += eval(ctx, (int)(i % count));
    double dt = bench_now_ns() - t0;
    if (dt >= batch_ms * 1e6 / 4.0 || calls >= (1L << 30)) {
      calls = (long)(batch_ms * 1e6 / (dt / (double)calls));
      if (calls < 1) calls = 1;
      break;
    }
    calls *= 4;
  }
  double *samples = (double *)malloc(sizeof(double) * (size_t)rounds);
  for (int r = 0; r <= rounds; r++) {
    double t0 = bench_now_ns();
    for (long i = 0; i < calls; i++) *checksum += eval(ctx, (int)((r + i) % count));
    double per_call = (bench_now_ns() - t0) / (double)calls;
    if (r > 0) samples[r - 1] = per_call;
  }
  qsort(samples, (size_t)rounds, sizeof(double), bench_compare);
  double median = rounds % 2 ? samples[rounds / 2]
                             : 0.5 * (samples[rounds / 2 - 1] + samples[rounds / 2]);
  free(samples);
  return median;
}

static void bench_print_vector(const char *label, int state, const double *v, int len) {
  printf("%s %d", label, state);
  for (int i = 0; i < len; i++) printf(" %.17g", v[i]);
  printf("\n");
}

#endif
