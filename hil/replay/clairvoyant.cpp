// The clairvoyant smooth floor's QP (clairvoyant.hpp): ADMM + active-set polish.
#include "replay/clairvoyant.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace prescient::hil {
namespace {

using SpMat = Eigen::SparseMatrix<double>;
using Vec = Eigen::VectorXd;
using Triplet = Eigen::Triplet<double>;

struct Qp {
  SpMat P, A;  // objective 1/2 v'Pv + q'v + c; rows l <= A v <= u
  Vec q, l, u;
  double c = 0;
};

// The QP in the free variables v = x_first..x_last.
Qp build(const ClairvoyantAxis& p) {
  const int first = p.first(), n = p.last - first + 1;
  if (n <= 0) throw std::invalid_argument("clairvoyant: no free tick");
  auto value = [&](int j) { return p.fixed[static_cast<std::size_t>(j)]; };
  Qp qp;
  qp.q = Vec::Zero(n);
  std::vector<Triplet> pt, at;
  for (const auto& s : p.samples) {
    if (s.j0 < 0 || s.j0 > p.last || (s.w1 != 0.0 && (s.j1 < 0 || s.j1 > p.last)))
      throw std::invalid_argument("clairvoyant: sample outside [0, last]");
    // residual = a'v - r
    double r = s.b;
    int idx[2];
    double w[2];
    int k = 0;
    for (int t = 0; t < 2; ++t) {
      const int j = t == 0 ? s.j0 : s.j1;
      const double wt = t == 0 ? s.w0 : s.w1;
      if (wt == 0.0) continue;
      if (j < first) {
        r -= wt * value(j);
      } else if (k > 0 && idx[0] == j - first) {
        w[0] += wt;
      } else {
        idx[k] = j - first;
        w[k] = wt;
        ++k;
      }
    }
    qp.c += r * r;
    for (int a = 0; a < k; ++a) {
      qp.q(idx[a]) -= 2.0 * w[a] * r;
      for (int b = 0; b < k; ++b) pt.emplace_back(idx[a], idx[b], 2.0 * w[a] * w[b]);
    }
  }
  qp.P.resize(n, n);
  qp.P.setFromTriplets(pt.begin(), pt.end());
  for (int i = 0; i < n; ++i)
    if (!(qp.P.coeff(i, i) > 0)) throw std::invalid_argument("clairvoyant: tick " + std::to_string(i + first) + " is not scored");
  std::vector<double> lo, hi;
  int row = 0;
  auto addRow = [&](const int* js, const double* cs, int terms, double bound) {
    double d = 0;
    bool any = false;
    for (int t = 0; t < terms; ++t) {
      if (js[t] < first) {
        d += cs[t] * value(js[t]);
      } else {
        at.emplace_back(row, js[t] - first, cs[t]);
        any = true;
      }
    }
    if (!any) return;
    lo.push_back(-bound - d);
    hi.push_back(bound - d);
    ++row;
  };
  for (int j = std::max(first, 1); j <= p.last; ++j) {
    const int js[2] = {j, j - 1};
    const double cs[2] = {1.0, -1.0};
    addRow(js, cs, 2, p.max_step);
  }
  if (p.max_second_difference > 0) {
    for (int k = std::max(p.accel_from, std::max(p.h, first - p.h)); k + p.h <= p.last; ++k) {
      const int js[3] = {k + p.h, k, k - p.h};
      const double cs[3] = {1.0, -2.0, 1.0};
      addRow(js, cs, 3, p.max_second_difference);
    }
  }
  qp.A.resize(row, n);
  qp.A.setFromTriplets(at.begin(), at.end());
  qp.l = Eigen::Map<Vec>(lo.data(), row);
  qp.u = Eigen::Map<Vec>(hi.data(), row);
  return qp;
}

double infNorm(const Vec& v) { return v.size() ? v.cwiseAbs().maxCoeff() : 0.0; }

double violation(const Qp& qp, const Vec& v) {
  const Vec a = qp.A * v;
  double m = 0;
  for (int i = 0; i < a.size(); ++i) m = std::max({m, a(i) - qp.u(i), qp.l(i) - a(i)});
  return m;
}

// Support function of the box [l, u] at y: sup over z in the box of y'z.
double support(const Qp& qp, const Vec& y) {
  double h = 0;
  for (int i = 0; i < y.size(); ++i) h += y(i) > 0 ? y(i) * qp.u(i) : y(i) * qp.l(i);
  return h;
}

// The KKT system of the rows `active` (side +1 upper, -1 lower) held at their
// bounds: [P A_a'; A_a 0] [v; y_a] = [-q; bound]. Quasi-definite regularisation
// -delta on the (2,2) block, then iterative refinement on the exact system.
bool solveKkt(const Qp& qp, const std::vector<int>& side, Vec& v, Vec& y) {
  const int n = static_cast<int>(qp.P.rows()), m = static_cast<int>(qp.A.rows());
  std::vector<int> act;
  for (int i = 0; i < m; ++i)
    if (side[static_cast<std::size_t>(i)] != 0) act.push_back(i);
  const int na = static_cast<int>(act.size());
  const SpMat At = qp.A.transpose();
  std::vector<Triplet> kt, k0;
  for (int c = 0; c < n; ++c)
    for (SpMat::InnerIterator it(qp.P, c); it; ++it) {
      kt.emplace_back(static_cast<int>(it.row()), c, it.value());
    }
  SpMat Aa(na, n);
  {
    std::vector<Triplet> t;
    for (int r = 0; r < na; ++r)
      for (SpMat::InnerIterator it(At, act[static_cast<std::size_t>(r)]); it; ++it) t.emplace_back(r, static_cast<int>(it.row()), it.value());
    Aa.setFromTriplets(t.begin(), t.end());
  }
  for (int c = 0; c < n; ++c)
    for (SpMat::InnerIterator it(Aa, c); it; ++it) {
      kt.emplace_back(n + static_cast<int>(it.row()), c, it.value());
      kt.emplace_back(c, n + static_cast<int>(it.row()), it.value());
    }
  k0 = kt;
  const double delta = 1e-11;
  for (int r = 0; r < na; ++r) kt.emplace_back(n + r, n + r, -delta);
  SpMat K(n + na, n + na), K0(n + na, n + na);
  K.setFromTriplets(kt.begin(), kt.end());
  K0.setFromTriplets(k0.begin(), k0.end());
  Eigen::SimplicialLDLT<SpMat> ldlt(K);
  if (ldlt.info() != Eigen::Success) return false;
  Vec rhs(n + na);
  rhs.head(n) = -qp.q;
  for (int r = 0; r < na; ++r) {
    const int i = act[static_cast<std::size_t>(r)];
    rhs(n + r) = side[static_cast<std::size_t>(i)] > 0 ? qp.u(i) : qp.l(i);
  }
  Vec s = ldlt.solve(rhs);
  for (int it = 0; it < 8; ++it) {
    const Vec res = rhs - K0 * s;
    if (infNorm(res) < 1e-15 * std::max(1.0, infNorm(rhs))) break;
    s += ldlt.solve(res);
  }
  if (!s.allFinite()) return false;
  v = s.head(n);
  y = Vec::Zero(m);
  for (int r = 0; r < na; ++r) y(act[static_cast<std::size_t>(r)]) = s(n + r);
  return true;
}

}  // namespace

ClairvoyantResult solveClairvoyant(const ClairvoyantAxis& p, const ClairvoyantSettings& s) {
  const Qp qp = build(p);
  const int n = static_cast<int>(qp.P.rows()), m = static_cast<int>(qp.A.rows());
  const SpMat At = qp.A.transpose();
  ClairvoyantResult res;
  res.rows = m;
  // ---- ADMM (OSQP's iteration: sigma, over-relaxation alpha, adaptive rho) ----
  const double sigma = 1e-6, alpha = 1.6;
  double rho = 0.1;
  SpMat Id(n, n);
  Id.setIdentity();
  const SpMat AtA = At * qp.A;
  Eigen::SimplicialLDLT<SpMat> K;  // banded: bandwidth h
  auto factor = [&] {
    K.compute(SpMat(qp.P + sigma * Id + rho * AtA));
    if (K.info() != Eigen::Success) throw std::runtime_error("clairvoyant: factorisation failed");
  };
  factor();
  Vec x = Vec::Zero(n), z = Vec::Zero(m), y = Vec::Zero(m);
  {  // start from the last fixed value held (feasible for the step rows)
    const double hold = p.fixed.empty() ? 0.0 : p.fixed.back();
    x.setConstant(hold);
    z = (qp.A * x).cwiseMax(qp.l).cwiseMin(qp.u);
  }
  const double eps = s.eps;
  int it = 0;
  for (; it < s.max_iterations; ++it) {
    const Vec rhs = sigma * x - qp.q + At * (rho * z - y);
    const Vec xt = K.solve(rhs);
    const Vec zt = qp.A * xt;
    const Vec xn = alpha * xt + (1 - alpha) * x;
    const Vec zh = alpha * zt + (1 - alpha) * z;
    const Vec zn = (zh + y / rho).cwiseMax(qp.l).cwiseMin(qp.u);
    y += rho * (zh - zn);
    x = xn;
    z = zn;
    if ((it + 1) % 25 == 0) {
      const Vec Ax = qp.A * x, Px = qp.P * x, Aty = At * y;
      const double rp = infNorm(Ax - z), rd = infNorm(Px + qp.q + Aty);
      const double sp = std::max(infNorm(Ax), infNorm(z)), sd = std::max({infNorm(Px), infNorm(Aty), infNorm(qp.q)});
      if (rp <= eps * std::max(sp, 1e-3) && rd <= eps * std::max(sd, 1e-3)) {
        ++it;
        break;
      }
      const double ratio = std::sqrt((rp / std::max(sp, 1e-30)) / std::max(rd / std::max(sd, 1e-30), 1e-30));
      const double nr = std::clamp(rho * ratio, 1e-6, 1e6);
      if (nr > 5 * rho || nr < rho / 5) {
        rho = nr;
        factor();
      }
    }
  }
  res.iterations = it;
  // ---- polish: primal-dual active set on the KKT system, from ADMM's guess ----
  Vec xb = x, yb = y;
  if (s.polish && m > 0) {
    std::vector<int> side(static_cast<std::size_t>(m), 0);
    for (int i = 0; i < m; ++i) {
      if (z(i) - qp.l(i) < -y(i)) side[static_cast<std::size_t>(i)] = -1;
      else if (qp.u(i) - z(i) < y(i)) side[static_cast<std::size_t>(i)] = 1;
    }
    Vec v, w;
    for (int k = 0; k < s.polish_iterations; ++k) {
      res.polish_iterations = k + 1;
      if (!solveKkt(qp, side, v, w)) break;
      const Vec a = qp.A * v;
      // Rows change side only beyond rounding (a degenerate row, at its bound with
      // a zero multiplier, would otherwise flip back and forth).
      const double tol_p = 1e-13 * std::max(1.0, std::max(infNorm(qp.u), infNorm(qp.l)));
      const double tol_y = 1e-12 * std::max(1.0, infNorm(qp.q));
      bool changed = false;
      for (int i = 0; i < m; ++i) {
        int& sd = side[static_cast<std::size_t>(i)];
        int ns = sd;
        if (sd == 1 && w(i) < -tol_y) ns = 0;
        else if (sd == -1 && w(i) > tol_y) ns = 0;
        else if (sd == 0 && a(i) > qp.u(i) + tol_p) ns = 1;
        else if (sd == 0 && a(i) < qp.l(i) - tol_p) ns = -1;
        changed = changed || ns != sd;
        sd = ns;
      }
      if (!changed) {
        bool signs = true;
        for (int i = 0; i < m; ++i) signs = signs && w(i) * side[static_cast<std::size_t>(i)] >= -tol_y;
        if (signs && violation(qp, v) <= tol_p) {
          xb = v;
          yb = w;
          res.polished = true;
        }
        break;
      }
    }
  }
  // ---- the result, its residuals and the dual bound ----
  res.primal_residual = std::max(0.0, violation(qp, xb));
  res.dual_residual = infNorm(qp.P * xb + qp.q + At * yb);
  res.x.assign(p.fixed.begin(), p.fixed.end());
  for (int i = 0; i < n; ++i) res.x.push_back(xb(i));
  for (const auto& sm : p.samples) {  // the objective from the samples (no cancellation against c)
    const double r = sm.w0 * res.x[static_cast<std::size_t>(sm.j0)] + (sm.w1 != 0.0 ? sm.w1 * res.x[static_cast<std::size_t>(sm.j1)] : 0.0) - sm.b;
    res.cost += r * r;
  }
  {
    Eigen::SimplicialLDLT<SpMat> Pf(qp.P);
    const Vec g = qp.q + At * yb;
    res.lower_bound = qp.c - 0.5 * g.dot(Pf.solve(g)) - support(qp, yb);
  }
  // Weak duality: the bound cannot exceed the cost of a feasible point. Above it
  // (beyond rounding), P^-1 was not computed accurately: refuse, never misreport.
  if (!(res.lower_bound <= res.cost + 1e-9 * std::max(res.cost, 1e-12) + res.primal_residual * infNorm(yb) * m))
    throw std::runtime_error("clairvoyant: the dual bound is above the cost (ill-conditioned objective)");
  for (int i = 0; i < m; ++i) res.active_rows += yb(i) != 0;
  res.y.assign(yb.data(), yb.data() + m);
  return res;
}

}  // namespace prescient::hil
