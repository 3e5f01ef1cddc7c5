/* MuJoCo peer of mbs-bench: mass matrix and bias forces of an MJCF model written by
 * mbs_bench::mjcf, timed through MuJoCo's C API (no Python in the loop).
 *
 * usage: mujoco_bench MODEL.xml STATES.txt ROUNDS BATCH_MS CHECK
 *
 * One evaluation is the minimal part of MuJoCo's forward pipeline that yields both quantities:
 * mj_kinematics, mj_comPos (body inertias and motion dofs in the CoM frame), mj_crb + the
 * inertia matrix (mj_makeM), mj_comVel and mj_rne with flg_acc = 0 (qfrc_bias = C(q, q')q' +
 * g(q), the bias forces k - q of mbs). Collision, constraints, actuation, sensors and the
 * factorisation of M are not part of it. See bench_common.h for the file formats. */
#include <mujoco/mujoco.h>
#include <string.h>

#include "bench_common.h"

typedef struct {
  const mjModel *m;
  mjData *d;
  const bench_states *s;
} ctx_t;

static void evaluate(const mjModel *m, mjData *d, const bench_states *s, int k) {
  memcpy(d->qpos, s->y + (size_t)k * s->dofs, sizeof(mjtNum) * (size_t)s->dofs);
  memcpy(d->qvel, s->yd + (size_t)k * s->dofs, sizeof(mjtNum) * (size_t)s->dofs);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_makeM(m, d);
  mj_comVel(m, d);
  mj_rne(m, d, 0, d->qfrc_bias);
}

static double eval_checksum(void *p, int k) {
  ctx_t *c = (ctx_t *)p;
  evaluate(c->m, c->d, c->s, k);
  return c->d->M[0] + c->d->qfrc_bias[0];
}

int main(int argc, char **argv) {
  if (argc != 6) {
    fprintf(stderr, "usage: mujoco_bench MODEL.xml STATES.txt ROUNDS BATCH_MS CHECK\n");
    return 1;
  }
  char error[1000] = "";
  mjModel *m = mj_loadXML(argv[1], NULL, error, sizeof(error));
  if (!m) {
    fprintf(stderr, "MuJoCo cannot load %s: %s\n", argv[1], error);
    return 1;
  }
  bench_states s;
  if (!bench_read_states(argv[2], &s)) return 1;
  if (m->nq != s.dofs || m->nv != s.dofs) {
    fprintf(stderr, "model has nq = %d, nv = %d; states have %d coordinates\n", m->nq, m->nv,
            s.dofs);
    return 1;
  }
  int rounds = atoi(argv[3]), check = atoi(argv[5]);
  double batch_ms = atof(argv[4]);
  mjData *d = mj_makeData(m);
  int n = s.dofs;
  double *full = (double *)malloc(sizeof(double) * (size_t)n * (size_t)n);
  printf("dofs %d\n", n);
  for (int k = 0; k < check && k < s.count; k++) {
    evaluate(m, d, &s, k);
    mj_fullM(m, d, full);
    bench_print_vector("M", k, full, n * n);
    bench_print_vector("bias", k, d->qfrc_bias, n);
  }
  ctx_t c = {m, d, &s};
  double checksum = 0.0;
  double ns = bench_median_ns(eval_checksum, &c, s.count, rounds < 1 ? 1 : rounds, batch_ms,
                              &checksum);
  printf("ns_per_eval %.3f\nchecksum %.17g\n", ns, checksum);
  free(full);
  mj_deleteData(d);
  mj_deleteModel(m);
  return 0;
}
