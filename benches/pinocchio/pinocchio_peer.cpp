// Native Pinocchio timing of M(q) (crba) and the TCP Jacobian (computeFrameJacobian,
// LOCAL_WORLD_ALIGNED) on a URDF robot: the C++ peer of esg's criterion bench
// crates/esg-core/benches/pinocchio_peer.rs. Built and run by benches/pinocchio/run.sh.
//
//   pinocchio_peer NAME URDF TCP_FRAME [--lock JOINT]... [--calls N] [--reps R] [--pool P]
//
// The model is reduced by locking the --lock joints at 0 (esg freezes joints off the base-TCP chain
// at 0). Configurations: a pool of P (default 1000) configurations uniform within the joint limits,
// drawn with splitmix64 (seed 20210501) exactly as the Rust bench draws them, cycled through.
// Warm-up, then R repetitions of N calls of each workload (round-robin); prints one line per workload
//   RESULT <name> <workload> median_ns=<x> min_ns=<x> max_ns=<x> calls=<N> reps=<R>
// Workloads: "M+J" (crba then computeFrameJacobian, as the issue names it), "M" (crba alone), "J"
// (computeFrameJacobian alone), and "Msym+J" (crba, then copying the upper triangle into the lower one:
// crba fills only the upper triangle, esg returns the full symmetric matrix).

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace
{
  // splitmix64; the Rust bench uses the same generator and seed.
  struct SplitMix64
  {
    std::uint64_t state;
    std::uint64_t next()
    {
      std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      return z ^ (z >> 31);
    }
    // Uniform in [0, 1) from the top 53 bits.
    double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  };

  volatile double g_sink = 0.0;

  struct Stats
  {
    double median, min, max;
  };

  Stats stats(std::vector<double> ns)
  {
    std::sort(ns.begin(), ns.end());
    return {ns[ns.size() / 2], ns.front(), ns.back()};
  }

  // ns per call of `calls` calls of `call`, cycling through the pool. Templated on the callable (no
  // std::function indirection inside the timed loop).
  template<typename Call>
  double ns_per_call(const Call & call, const std::vector<Eigen::VectorXd> & pool, long calls)
  {
    const std::size_t n = pool.size();
    const auto t0 = std::chrono::steady_clock::now();
    for (long i = 0; i < calls; ++i) call(pool[static_cast<std::size_t>(i) % n]);
    const auto t1 = std::chrono::steady_clock::now();
    return std::chrono::duration<double, std::nano>(t1 - t0).count() / static_cast<double>(calls);
  }

  // The calls under test. Not inlined into the timing loop, so that `valgrind --tool=callgrind` can
  // count their instructions per call (inclusive cost / calls), as for the Rust bench's functions.
  struct Ctx
  {
    const pinocchio::Model & model;
    pinocchio::Data & data;
    pinocchio::FrameIndex fid;
    pinocchio::Data::Matrix6x & J;
  };

  __attribute__((noinline)) void call_mj(Ctx & c, const Eigen::VectorXd & q)
  {
    pinocchio::crba(c.model, c.data, q);
    pinocchio::computeFrameJacobian(c.model, c.data, q, c.fid, pinocchio::LOCAL_WORLD_ALIGNED, c.J);
    g_sink = c.data.M(0, 0) + c.J(0, 0);
  }

  __attribute__((noinline)) void call_m(Ctx & c, const Eigen::VectorXd & q)
  {
    pinocchio::crba(c.model, c.data, q);
    g_sink = c.data.M(0, 0);
  }

  __attribute__((noinline)) void call_j(Ctx & c, const Eigen::VectorXd & q)
  {
    pinocchio::computeFrameJacobian(c.model, c.data, q, c.fid, pinocchio::LOCAL_WORLD_ALIGNED, c.J);
    g_sink = c.J(0, 0);
  }

  // crba fills the upper triangle only; esg returns the full symmetric M.
  __attribute__((noinline)) void call_msym_j(Ctx & c, const Eigen::VectorXd & q)
  {
    pinocchio::crba(c.model, c.data, q);
    c.data.M.triangularView<Eigen::StrictlyLower>() = c.data.M.transpose().triangularView<Eigen::StrictlyLower>();
    pinocchio::computeFrameJacobian(c.model, c.data, q, c.fid, pinocchio::LOCAL_WORLD_ALIGNED, c.J);
    g_sink = c.data.M(c.model.nv - 1, 0) + c.J(0, 0);
  }

  [[noreturn]] void usage(const char * msg)
  {
    std::fprintf(stderr, "pinocchio_peer: %s\nusage: pinocchio_peer NAME URDF TCP_FRAME [--lock JOINT]... "
                         "[--calls N] [--reps R] [--pool P]\n", msg);
    std::exit(2);
  }
} // namespace

int main(int argc, char ** argv)
{
  if (argc < 4) usage("missing arguments");
  const std::string name = argv[1], urdf = argv[2], tcp = argv[3];
  std::vector<std::string> locked_names;
  long calls = 200000;
  int reps = 9;
  std::size_t pool_size = 1000;
  for (int i = 4; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(("no value after " + a).c_str());
    if (a == "--lock") locked_names.push_back(argv[++i]);
    else if (a == "--calls") calls = std::atol(argv[++i]);
    else if (a == "--reps") reps = std::atoi(argv[++i]);
    else if (a == "--pool") pool_size = static_cast<std::size_t>(std::atol(argv[++i]));
    else usage(("unknown option " + a).c_str());
  }
  if (calls <= 0 || reps <= 0 || pool_size == 0) usage("--calls, --reps and --pool must be positive");

  pinocchio::Model full;
  pinocchio::urdf::buildModel(urdf, full);
  pinocchio::Model model = full;
  if (!locked_names.empty())
  {
    std::vector<pinocchio::JointIndex> locked;
    for (const auto & j : locked_names)
    {
      if (!full.existJointName(j)) usage(("no joint " + j + " in " + urdf).c_str());
      locked.push_back(full.getJointId(j));
    }
    model = pinocchio::buildReducedModel(full, locked, pinocchio::neutral(full));
  }
  if (!model.existFrame(tcp)) usage(("no frame " + tcp + " in " + urdf).c_str());
  if (model.nq != model.nv) usage("nq != nv (a continuous joint?): the configuration pool assumes nq == nv");
  const pinocchio::FrameIndex fid = model.getFrameId(tcp);
  pinocchio::Data data(model);

  // Configurations uniform within the limits ([-pi, pi] where a joint has none), row by row as the
  // Rust bench draws them.
  SplitMix64 rng{20210501ULL};
  std::vector<Eigen::VectorXd> pool(pool_size, Eigen::VectorXd(model.nq));
  for (auto & q : pool)
    for (int k = 0; k < model.nq; ++k)
    {
      double lo = model.lowerPositionLimit[k], hi = model.upperPositionLimit[k];
      if (!std::isfinite(lo) || !std::isfinite(hi) || lo >= hi) lo = -M_PI, hi = M_PI;
      q[k] = lo + (hi - lo) * rng.uniform();
    }

  pinocchio::Data::Matrix6x J = pinocchio::Data::Matrix6x::Zero(6, model.nv);
  std::printf("INFO %s pinocchio %s nq=%d tcp=%s frame_id=%zu pool=%zu calls=%ld reps=%d\n", name.c_str(),
              PINOCCHIO_VERSION, model.nq, tcp.c_str(), static_cast<std::size_t>(fid), pool_size, calls, reps);
  // One configuration's numbers, to compare with esg by eye if needed.
  pinocchio::crba(model, data, pool[0]);
  pinocchio::computeFrameJacobian(model, data, pool[0], fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
  std::printf("INFO %s q0[0]=%.17g M(q0)[0,0]=%.17g M(q0)[0,%d]=%.17g J(q0)[0,0]=%.17g J(q0)[5,%d]=%.17g\n",
              name.c_str(), pool[0][0], data.M(0, 0), model.nv - 1, data.M(0, model.nv - 1), J(0, 0), model.nv - 1,
              J(5, model.nv - 1));

  Ctx ctx{model, data, fid, J};
  const auto mj = [&](const Eigen::VectorXd & q) { call_mj(ctx, q); };
  const auto m = [&](const Eigen::VectorXd & q) { call_m(ctx, q); };
  const auto j = [&](const Eigen::VectorXd & q) { call_j(ctx, q); };
  const auto msym_j = [&](const Eigen::VectorXd & q) { call_msym_j(ctx, q); };

  const auto report = [&](const char * label, const Stats & s) {
    std::printf("RESULT %s %s median_ns=%.2f min_ns=%.2f max_ns=%.2f calls=%ld reps=%d\n", name.c_str(), label,
                s.median, s.min, s.max, calls, reps);
    std::fflush(stdout);
  };
  // Warm-up, then the repetitions round-robin over the workloads, so that a change of machine load
  // disturbs them all alike.
  const long warm_up = calls / 4 + 1000;
  ns_per_call(mj, pool, warm_up), ns_per_call(m, pool, warm_up), ns_per_call(j, pool, warm_up);
  ns_per_call(msym_j, pool, warm_up);
  std::vector<double> t_mj, t_m, t_j, t_msym_j;
  for (int r = 0; r < reps; ++r)
  {
    t_mj.push_back(ns_per_call(mj, pool, calls));
    t_m.push_back(ns_per_call(m, pool, calls));
    t_j.push_back(ns_per_call(j, pool, calls));
    t_msym_j.push_back(ns_per_call(msym_j, pool, calls));
  }
  report("M+J", stats(t_mj));
  report("M", stats(t_m));
  report("J", stats(t_j));
  report("Msym+J", stats(t_msym_j));
  return 0;
}
