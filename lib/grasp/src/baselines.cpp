// Scores of the earlier heuristics (thesis 2.1.6 eq 13-14, 2.2.6 eq 19-20).
#include "probgrasp/grasp/baselines.hpp"

#include <cmath>
#include <limits>

namespace probgrasp::grasp {

double energyScore(const Contact& l, const Contact& r, const EnergyParams& p) {
  // eq 14: E_g = kappa ||c_l - c_r|| / 2; eq 13 with w = 0: G_s = 1 / E_g.
  const double e = 0.5 * p.kappa_n_per_m * (l.position - r.position).norm();
  return e > 0 ? 1.0 / e : std::numeric_limits<double>::infinity();
}

double pairScore(const Contact& l, const Contact& r) {
  const Eigen::Vector3d d = l.position - r.position;
  const double n = d.norm();
  if (!(n > 0)) return 0.0;
  const Eigen::Vector3d u = d / n;  // u_lr; u_rl = -u_lr
  return 0.5 * (l.normal.dot(u) - r.normal.dot(u));
}

double clusterQuality(const std::vector<Contact>& c, const std::vector<ContactPair>& pairs,
                      const Eigen::Isometry3d& T_W_tcp, const ClusterParams& p, size_t* members) {
  const Eigen::Isometry3d T_tcp_W = T_W_tcp.inverse();
  const double hl = 0.5 * p.contact_length_m, hw = 0.5 * p.pad_width_m;
  // Within a pad: depth along the approach (z) and offset across the pad (x) bounded;
  // the pad's side is the sign of y (the closing axis).
  auto onPad = [&](const Eigen::Vector3d& q) { return std::abs(q.z()) <= hl && std::abs(q.x()) <= hw; };
  size_t count = 0;
  double sum = 0;
  for (const ContactPair& pr : pairs) {
    const Eigen::Vector3d qa = T_tcp_W * c[pr.a].position, qb = T_tcp_W * c[pr.b].position;
    if (!onPad(qa) || !onPad(qb)) continue;
    if (!((qa.y() > 0 && qb.y() < 0) || (qa.y() < 0 && qb.y() > 0))) continue;  // one contact per pad
    ++count;
    sum += pairScore(c[pr.a], c[pr.b]);
  }
  if (members) *members = count;
  if (count == 0) return 0.0;
  // eq 20 read as (1 - exp(-sigma |D|)) * mean s (the header's reading).
  return (1.0 - std::exp(-p.sigma * double(count))) * (sum / double(count));
}

}  // namespace probgrasp::grasp
