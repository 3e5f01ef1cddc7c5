/* Pinocchio peer of mbs-bench: mass matrix (CRBA) and bias forces (nonLinearEffects, i.e.
 * RNEA at zero acceleration: C(q, v)v + g(q), the bias forces k - q of mbs) of a chain built
 * from the peer-chain file written by mbs_bench::peer_chain (the same file that
 * mbs-bench/python/peer_identity.py builds its pin.Model from), timed in C++ (no Python in
 * the loop).
 *
 * usage: pinocchio_bench CHAIN.txt STATES.txt ROUNDS BATCH_MS CHECK
 *
 * The algorithm templates are compiled in this translation unit (-O3), not taken from the
 * explicit instantiations of libpinocchio_default. See bench_common.h for the states and
 * output formats, mbs-bench/src/peer_chain.rs for the chain file. */
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "bench_common.h"
}

namespace {

struct Context {
  const pinocchio::Model *model;
  pinocchio::Data *data;
  const bench_states *states;
  Eigen::VectorXd q, v;
};

void evaluate(Context &c, int k) {
  const int n = c.states->dofs;
  c.q = Eigen::Map<const Eigen::VectorXd>(c.states->y + static_cast<size_t>(k) * n, n);
  c.v = Eigen::Map<const Eigen::VectorXd>(c.states->yd + static_cast<size_t>(k) * n, n);
  pinocchio::crba(*c.model, *c.data, c.q);
  pinocchio::nonLinearEffects(*c.model, *c.data, c.q, c.v);
}

double eval_checksum(void *p, int k) {
  Context &c = *static_cast<Context *>(p);
  evaluate(c, k);
  return c.data->M(0, 0) + c.data->nle[0];
}

/* Build the model from a peer-chain file: `gravity gx gy gz`, `joint NAME PARENT AXIS ox oy oz`
 * (PARENT 0 = the world, joints numbered from 1 in file order; the joint frame is the parent
 * joint's frame translated by (ox, oy, oz) m; AXIS x, y or z, right-handed revolute), `body
 * JOINT mass cx cy cz ixx iyy izz ixy ixz iyz` (kg, CoG in m and inertia about the CoG in
 * kg m^2, both in the joint's frame); `#` starts a comment line. */
bool load_chain(const char *path, pinocchio::Model &model) {
  std::ifstream file(path);
  if (!file) {
    std::fprintf(stderr, "cannot open chain file %s\n", path);
    return false;
  }
  std::string line;
  int number = 0;
  while (std::getline(file, line)) {
    number++;
    std::istringstream in(line);
    std::string kind;
    if (!(in >> kind) || kind[0] == '#') continue;
    bool ok = false;
    if (kind == "gravity") {
      double g[3];
      ok = static_cast<bool>(in >> g[0] >> g[1] >> g[2]);
      model.gravity.linear(Eigen::Vector3d(g[0], g[1], g[2]));
      model.gravity.angular(Eigen::Vector3d::Zero());
    } else if (kind == "joint") {
      std::string name, axis;
      int parent = -1;
      double o[3];
      ok = static_cast<bool>(in >> name >> parent >> axis >> o[0] >> o[1] >> o[2]) &&
           parent >= 0 && parent < static_cast<int>(model.njoints);
      if (ok) {
        const pinocchio::SE3 placement(Eigen::Matrix3d::Identity(),
                                       Eigen::Vector3d(o[0], o[1], o[2]));
        if (axis == "x")
          model.addJoint(parent, pinocchio::JointModelRX(), placement, name);
        else if (axis == "y")
          model.addJoint(parent, pinocchio::JointModelRY(), placement, name);
        else if (axis == "z")
          model.addJoint(parent, pinocchio::JointModelRZ(), placement, name);
        else
          ok = false;
      }
    } else if (kind == "body") {
      int joint = -1;
      double mass, c[3], i[6];
      ok = static_cast<bool>(in >> joint >> mass >> c[0] >> c[1] >> c[2] >> i[0] >> i[1] >> i[2] >>
                             i[3] >> i[4] >> i[5]) &&
           joint >= 1 && joint < static_cast<int>(model.njoints);
      if (ok) {
        Eigen::Matrix3d inertia;
        inertia << i[0], i[3], i[4], i[3], i[1], i[5], i[4], i[5], i[2];
        model.appendBodyToJoint(
            joint, pinocchio::Inertia(mass, Eigen::Vector3d(c[0], c[1], c[2]), inertia),
            pinocchio::SE3::Identity());
      }
    }
    if (!ok) {
      std::fprintf(stderr, "%s:%d: cannot read `%s`\n", path, number, line.c_str());
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: pinocchio_bench CHAIN.txt STATES.txt ROUNDS BATCH_MS CHECK\n");
    return 1;
  }
  pinocchio::Model model;
  if (!load_chain(argv[1], model)) return 1;
  bench_states s;
  if (!bench_read_states(argv[2], &s)) return 1;
  if (model.nq != s.dofs || model.nv != s.dofs) {
    std::fprintf(stderr, "model has nq = %d, nv = %d; states have %d coordinates\n", model.nq,
                 model.nv, s.dofs);
    return 1;
  }
  const int n = s.dofs;
  const int rounds = std::atoi(argv[3]), check = std::atoi(argv[5]);
  const double batch_ms = std::atof(argv[4]);
  pinocchio::Data data(model);
  Context c{&model, &data, &s, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  std::printf("dofs %d\n", n);
  std::vector<double> full(static_cast<size_t>(n) * n);
  for (int k = 0; k < check && k < s.count; k++) {
    evaluate(c, k);
    // CRBA fills the upper triangle only; the matrix is symmetric.
    for (int i = 0; i < n; i++)
      for (int j = 0; j < n; j++) full[i * n + j] = i <= j ? data.M(i, j) : data.M(j, i);
    bench_print_vector("M", k, full.data(), n * n);
    bench_print_vector("bias", k, data.nle.data(), n);
  }
  double checksum = 0.0;
  const double ns =
      bench_median_ns(eval_checksum, &c, s.count, rounds < 1 ? 1 : rounds, batch_ms, &checksum);
  std::printf("ns_per_eval %.3f\nchecksum %.17g\n", ns, checksum);
  return 0;
}
