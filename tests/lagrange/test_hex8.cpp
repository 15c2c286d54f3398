// Tests of the 8-node hexahedron (src/lagrange/hex8.*). Every expected value is an independent
// truth: the analytic St VK law, surface integrals of a uniform stress, volumes from a separate
// 4×4×4 quadrature written here, eigenvalues of the assembled M⁻¹K, central-difference runs.
// Eigen 3.4's dynamic-size tridiagonalisation trips a GCC 12 -Wmaybe-uninitialized false positive
// inside Eigen (TriangularMatrixVector.h) when Eigen is not a system include (the hand build);
// the dense eigen-solver is used here only as the test's truth.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop

#include "lagrange/hex8.hpp"

#include <gtest/gtest.h>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "core/error.hpp"

namespace rb::lagrange {
namespace {

// ---- test fixtures written independently of the code under test ---------------------------

struct Mesh {
  std::vector<double> X, Y, Z;  // reference positions [m]
  std::vector<Index> conn;      // 8 node ids per element
  std::vector<double> x, y, z;  // current positions [m]
  Index n_nodes() const { return static_cast<Index>(X.size()); }
  Index n_elements() const { return static_cast<Index>(conn.size() / 8); }
  ConstVec3Spans ref() const { return {X, Y, Z}; }
  ConstVec3Spans cur() const { return {x, y, z}; }
  void set_current_to_reference() { x = X, y = Y, z = Z; }
};

// n×n×n cubes of side h in [0, n h]³, node (i, j, k) = i + (n+1)(j + (n+1) k).
Mesh box_mesh(int n, double h) {
  Mesh m;
  const int np = n + 1;
  for (int k = 0; k < np; ++k)
    for (int j = 0; j < np; ++j)
      for (int i = 0; i < np; ++i) {
        m.X.push_back(i * h);
        m.Y.push_back(j * h);
        m.Z.push_back(k * h);
      }
  auto id = [np](int i, int j, int k) { return static_cast<Index>(i + np * (j + np * k)); };
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Index c[8] = {id(i, j, k),         id(i + 1, j, k),         id(i + 1, j + 1, k),
                            id(i, j + 1, k),     id(i, j, k + 1),         id(i + 1, j, k + 1),
                            id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        m.conn.insert(m.conn.end(), c, c + 8);
      }
  m.set_current_to_reference();
  return m;
}

// 2×2×2 mesh, side 2: the interior node and the six face-centre nodes moved (face centres within
// their face, so the boundary stays planar): no element is a parallelepiped.
Mesh distorted_patch_mesh() {
  Mesh m = box_mesh(2, 1.0);
  auto id = [](int i, int j, int k) { return static_cast<std::size_t>(i + 3 * (j + 3 * k)); };
  auto move = [&](std::size_t n, double dx, double dy, double dz) {
    m.X[n] += dx, m.Y[n] += dy, m.Z[n] += dz;
  };
  move(id(1, 1, 1), 0.23, -0.17, 0.11);
  move(id(1, 1, 0), 0.12, 0.07, 0.0);
  move(id(1, 1, 2), -0.09, 0.14, 0.0);
  move(id(1, 0, 1), 0.08, 0.0, -0.13);
  move(id(1, 2, 1), -0.15, 0.0, 0.06);
  move(id(0, 1, 1), 0.0, 0.1, 0.12);
  move(id(2, 1, 1), 0.0, -0.11, -0.07);
  m.set_current_to_reference();
  return m;
}

// One element, unit cube with every node moved (non-planar faces).
Mesh distorted_single() {
  Mesh m = box_mesh(1, 1.0);
  const double d[8][3] = {{0.05, -0.03, 0.02}, {0.11, 0.04, -0.06}, {-0.07, 0.13, 0.03}, {0.02, -0.09, 0.08},
                          {-0.04, 0.06, -0.1}, {0.09, -0.05, 0.12}, {0.15, 0.1, -0.04}, {-0.08, 0.03, 0.07}};
  for (std::size_t a = 0; a < 8; ++a) m.X[a] += d[a][0], m.Y[a] += d[a][1], m.Z[a] += d[a][2];
  m.set_current_to_reference();
  return m;
}

// Place current nodes at c + A (X − X0) + t.
void map_affine(Mesh& m, const Eigen::Matrix3d& A, const Eigen::Vector3d& t = Eigen::Vector3d::Zero()) {
  for (std::size_t n = 0; n < m.X.size(); ++n) {
    const Eigen::Vector3d p = A * Eigen::Vector3d(m.X[n], m.Y[n], m.Z[n]) + t;
    m.x[n] = p(0), m.y[n] = p(1), m.z[n] = p(2);
  }
}

Eigen::Matrix3d rotation(const Eigen::Vector3d& axis, double angle_rad) {
  return Eigen::AngleAxisd(angle_rad, axis.normalized()).toRotationMatrix();
}

// Analytic St VK: S = λ tr(E) I + 2 μ E with E = ½(FᵀF − I), λ, μ from E and ν directly.
struct Lame {
  double lambda, mu;
};
Lame lame(double young, double nu) {
  return {young * nu / ((1 + nu) * (1 - 2 * nu)), young / (2 * (1 + nu))};
}
Eigen::Matrix3d analytic_S(const Eigen::Matrix3d& F, Lame l) {
  const Eigen::Matrix3d E = 0.5 * (F.transpose() * F - Eigen::Matrix3d::Identity());
  return l.lambda * E.trace() * Eigen::Matrix3d::Identity() + 2 * l.mu * E;
}
double analytic_psi(const Eigen::Matrix3d& F, Lame l) {
  const Eigen::Matrix3d E = 0.5 * (F.transpose() * F - Eigen::Matrix3d::Identity());
  double EE = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EE += E(i, j) * E(i, j);
  return 0.5 * l.lambda * E.trace() * E.trace() + l.mu * EE;
}

// Trilinear map of one element, written here: N_a(ξ) and the 4×4×4 Gauss rule (exact for the
// degree-3-per-variable integrands N_a det J and det J).
constexpr int kSign[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                             {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
struct Gauss4 {
  double p[4], w[4];
};
Gauss4 gauss4() {
  const double a = std::sqrt(3.0 / 7.0 - 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double b = std::sqrt(3.0 / 7.0 + 2.0 / 7.0 * std::sqrt(6.0 / 5.0));
  const double wa = (18.0 + std::sqrt(30.0)) / 36.0, wb = (18.0 - std::sqrt(30.0)) / 36.0;
  return {{-b, -a, a, b}, {wb, wa, wa, wb}};
}
// ∫ N_a ρ dV0 for each node and the volume, by 4×4×4 quadrature.
void independent_mass_and_volume(const Mesh& m, Index e, double rho, double mass[8], double& volume) {
  const Gauss4 q = gauss4();
  volume = 0;
  for (int a = 0; a < 8; ++a) mass[a] = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        const double xi[3] = {q.p[i], q.p[j], q.p[k]};
        Eigen::Matrix3d Jm = Eigen::Matrix3d::Zero();
        double N[8];
        for (int a = 0; a < 8; ++a) {
          const auto n = static_cast<std::size_t>(m.conn[static_cast<std::size_t>(8 * e + a)]);
          const double Xa[3] = {m.X[n], m.Y[n], m.Z[n]};
          double f[3];
          for (int d = 0; d < 3; ++d) f[d] = 1 + kSign[a][d] * xi[d];
          N[a] = f[0] * f[1] * f[2] / 8;
          const double dN[3] = {kSign[a][0] * f[1] * f[2] / 8, kSign[a][1] * f[0] * f[2] / 8,
                                kSign[a][2] * f[0] * f[1] / 8};
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) Jm(r, c) += Xa[r] * dN[c];
        }
        const double wdet = q.w[i] * q.w[j] * q.w[k] * Jm.determinant();
        volume += wdet;
        for (int a = 0; a < 8; ++a) mass[a] += rho * N[a] * wdet;
      }
}

StVenantKirchhoff rock() { return StVenantKirchhoff::from_young_poisson(10e9, 0.25, 2500.0); }

struct Forces {
  std::vector<double> x, y, z;
  explicit Forces(Index n) : x(static_cast<std::size_t>(n)), y(x), z(x) {}
  Vec3Spans spans() { return {x, y, z}; }
  Eigen::Vector3d at(Index n) const {
    const auto i = static_cast<std::size_t>(n);
    return {x[i], y[i], z[i]};
  }
};

struct Cauchy {
  std::vector<double> xx, yy, zz, xy, yz, zx;
  explicit Cauchy(Index ne) : xx(static_cast<std::size_t>(ne)), yy(xx), zz(xx), xy(xx), yz(xx), zx(xx) {}
  Sym6Spans spans() { return {xx, yy, zz, xy, yz, zx}; }
  Eigen::Matrix3d at(Index e) const {
    const auto i = static_cast<std::size_t>(e);
    Eigen::Matrix3d s;
    s << xx[i], xy[i], zx[i], xy[i], yy[i], yz[i], zx[i], yz[i], zz[i];
    return s;
  }
};

double max_abs(const Eigen::MatrixXd& a) { return a.cwiseAbs().maxCoeff(); }

// ---- material and reference store ---------------------------------------------------------

TEST(Hex8, LameParametersOfRock) {
  const StVenantKirchhoff m = rock();  // ν = 1/4 gives λ = μ = E / 2.5
  EXPECT_NEAR(m.lambda_Pa, 4e9, 1e-6);
  EXPECT_NEAR(m.mu_Pa, 4e9, 1e-6);
  EXPECT_NEAR(m.dilatational_wave_speed_m_s(), std::sqrt(12e9 / 2500.0), 1e-9);
  EXPECT_THROW(StVenantKirchhoff::from_young_poisson(1e9, 0.5, 1000), rb::Error);
  EXPECT_THROW(StVenantKirchhoff::from_young_poisson(1e9, 0.3, -1), rb::Error);
}

TEST(Hex8, ReferenceGradientsReproduceIdentityAndVolume) {
  // Σ_a ∇0N_a = 0 and Σ_a X_a ⊗ ∇0N_a = I at every Gauss point; V0 from the 4×4×4 rule.
  const Mesh m = distorted_single();
  const Hex8Reference ref(m.ref(), m.conn);
  for (int g = 0; g < kHex8Gauss; ++g) {
    Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int a = 0; a < 8; ++a) {
      const Eigen::Vector3d d(ref.dN_dX(0, g)[a], ref.dN_dY(0, g)[a], ref.dN_dZ(0, g)[a]);
      const auto n = static_cast<std::size_t>(m.conn[static_cast<std::size_t>(a)]);
      F += Eigen::Vector3d(m.X[n], m.Y[n], m.Z[n]) * d.transpose();
      sum += d;
    }
    EXPECT_LT(max_abs(F - Eigen::Matrix3d::Identity()), 1e-14);
    EXPECT_LT(sum.cwiseAbs().maxCoeff(), 1e-14);
  }
  double mass[8], V = 0;
  independent_mass_and_volume(m, 0, 1.0, mass, V);
  EXPECT_NEAR(ref.volume0(0), V, 1e-14 * V);
}

TEST(Hex8, InvertedReferenceElementIsRejectedByName) {
  Mesh m = box_mesh(1, 1.0);
  const Mesh two = box_mesh(1, 1.0);
  for (std::size_t n = 0; n < 8; ++n) {  // second, disjoint element with top and bottom swapped
    m.X.push_back(two.X[n] + 3.0), m.Y.push_back(two.Y[n]), m.Z.push_back(two.Z[n]);
  }
  const Index flipped[8] = {12, 13, 15, 14, 8, 9, 11, 10};  // mirror image: det J0 < 0
  m.conn.insert(m.conn.end(), flipped, flipped + 8);
  try {
    const Hex8Reference ref(m.ref(), m.conn);
    FAIL() << "an inverted reference element was accepted";
  } catch (const rb::Error& err) {
    EXPECT_NE(std::string(err.what()).find("element 1"), std::string::npos) << err.what();
  }
}

// ---- patch test ---------------------------------------------------------------------------

// Expected nodal forces for a uniform first Piola–Kirchhoff stress P on a box mesh whose boundary
// faces are planar: f_a = Σ_faces P N_face ∫_face N_a dA0 (divergence theorem, Div P = 0), with the
// face integrals by 2×2 Gauss on each bilinear boundary quad (exact: degree 2 per variable).
std::vector<Eigen::Vector3d> uniform_stress_nodal_forces(const Mesh& m, int n, const Eigen::Matrix3d& P) {
  std::vector<Eigen::Vector3d> f(m.X.size(), Eigen::Vector3d::Zero());
  const int np = n + 1;
  auto node = [np](int c[3]) { return static_cast<std::size_t>(c[0] + np * (c[1] + np * c[2])); };
  const double r = 1 / std::sqrt(3.0);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Eigen::Vector3d N = Eigen::Vector3d::Zero();
      N(axis) = side ? 1.0 : -1.0;
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          std::size_t q[4];
          const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
          for (int c = 0; c < 4; ++c) {
            int idx[3];
            idx[axis] = side ? n : 0, idx[u] = i + di[c], idx[v] = j + dj[c];
            q[c] = node(idx);
          }
          for (int gi = 0; gi < 2; ++gi)
            for (int gj = 0; gj < 2; ++gj) {
              const double s = gi ? r : -r, t = gj ? r : -r;
              const double Nq[4] = {(1 - s) * (1 - t) / 4, (1 + s) * (1 - t) / 4, (1 + s) * (1 + t) / 4,
                                    (1 - s) * (1 + t) / 4};
              const double ds[4] = {-(1 - t) / 4, (1 - t) / 4, (1 + t) / 4, -(1 + t) / 4};
              const double dt[4] = {-(1 - s) / 4, -(1 + s) / 4, (1 + s) / 4, (1 - s) / 4};
              Eigen::Vector3d xs = Eigen::Vector3d::Zero(), xt = Eigen::Vector3d::Zero();
              for (int c = 0; c < 4; ++c) {
                const Eigen::Vector3d p(m.X[q[c]], m.Y[q[c]], m.Z[q[c]]);
                xs += ds[c] * p, xt += dt[c] * p;
              }
              const double dA = xs.cross(xt).norm();
              for (int c = 0; c < 4; ++c) f[q[c]] += Nq[c] * dA * (P * N);
            }
        }
    }
  return f;
}

void run_patch_test(const Eigen::Matrix3d& Fu, const char* label) {
  Mesh m = distorted_patch_mesh();
  const StVenantKirchhoff mat = rock();
  const Lame l = lame(10e9, 0.25);
  map_affine(m, Fu, Eigen::Vector3d(3.0, -2.0, 7.0));
  const Hex8Reference ref(m.ref(), m.conn);
  Forces f(m.n_nodes());
  Cauchy sig(m.n_elements());
  Hex8ForceOptions opt;
  opt.cauchy = sig.spans();
  const Hex8ForceResult res = internal_forces(ref, m.conn, mat, {0, m.n_elements()}, m.cur(), f.spans(), opt);
  EXPECT_EQ(res.n_inverted, 0);

  const Eigen::Matrix3d S = analytic_S(Fu, l);
  const Eigen::Matrix3d P = Fu * S;
  const Eigen::Matrix3d sigma = Fu * S * Fu.transpose() / Fu.determinant();
  // Round-off: F carries ~1e-16 absolute error, so E ~1e-16 and S ~1e-16 E_young whatever |S|.
  const double E_young = 10e9;
  const double s_tol = 1e-11 * max_abs(S) + 1e-14 * E_young;
  for (Index e = 0; e < m.n_elements(); ++e) {
    for (int g = 0; g < kHex8Gauss; ++g) {
      const Hex8PointState ps = point_state(ref, m.conn, mat, m.cur(), e, g);
      EXPECT_LT(max_abs(ps.F - Fu), 1e-13) << label << " e " << e << " g " << g;
      EXPECT_LT(max_abs(ps.S - S), s_tol) << label << " e " << e << " g " << g;
    }
    EXPECT_LT(max_abs(sig.at(e) - sigma), 1e-11 * max_abs(sigma) + 1e-14 * E_young) << label << " e " << e;
  }
  const std::vector<Eigen::Vector3d> expected = uniform_stress_nodal_forces(m, 2, P);
  const double f_scale = max_abs(P) * 1.0;  // |P| × face area per node (h = 1 m)
  const double f_tol = 1e-11 * f_scale + 1e-14 * E_young * 1.0;
  double worst = 0;
  for (Index n = 0; n < m.n_nodes(); ++n)
    worst = std::max(worst, (f.at(n) - expected[static_cast<std::size_t>(n)]).cwiseAbs().maxCoeff());
  EXPECT_LT(worst, f_tol) << label;
  const Eigen::Vector3d interior = f.at(13);  // node (1,1,1): no face, net force zero
  EXPECT_LT(interior.cwiseAbs().maxCoeff(), f_tol) << label;
  std::printf("[patch %s] max |f - f_exact| / |P| h^2 = %.2e, interior |f| / |P| h^2 = %.2e\n", label,
              worst / f_scale, interior.cwiseAbs().maxCoeff() / f_scale);
}

TEST(Hex8, PatchTestSmallUniformDeformation) {
  Eigen::Matrix3d A;
  A << 0.7, -0.3, 0.2, 0.4, -0.5, 0.9, -0.6, 0.1, 0.3;
  run_patch_test(Eigen::Matrix3d::Identity() + 1e-4 * A, "small");
}

TEST(Hex8, PatchTestFiniteUniformDeformation) {
  Eigen::Matrix3d F;
  F << 1.1, 0.2, 0.05, -0.1, 0.95, 0.15, 0.03, -0.08, 1.2;
  run_patch_test(F, "finite");
}

// ---- objectivity --------------------------------------------------------------------------

TEST(Hex8, RigidRotationInIncrementsGivesZeroStressAndForce) {
  // 90° about an oblique axis in 100 increments, applied incrementally to the current positions
  // (as an explicit code would), block far from the origin.
  Mesh m = distorted_patch_mesh();
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  map_affine(m, Eigen::Matrix3d::Identity(), Eigen::Vector3d(150.0, -80.0, 300.0));
  const Eigen::Vector3d centre(151.0, -79.0, 301.0);
  const Eigen::Matrix3d R_inc = rotation(Eigen::Vector3d(1, 2, 3), std::numbers::pi / 2 / 100);
  const double E_young = 10e9;
  double worst_sigma = 0, worst_f = 0, worst_energy = 0;
  for (int step = 1; step <= 100; ++step) {
    for (std::size_t n = 0; n < m.x.size(); ++n) {
      const Eigen::Vector3d p = centre + R_inc * (Eigen::Vector3d(m.x[n], m.y[n], m.z[n]) - centre);
      m.x[n] = p(0), m.y[n] = p(1), m.z[n] = p(2);
    }
    Forces f(m.n_nodes());
    Cauchy sig(m.n_elements());
    Hex8ForceOptions opt;
    opt.cauchy = sig.spans();
    const Hex8ForceResult res = internal_forces(ref, m.conn, mat, {0, m.n_elements()}, m.cur(), f.spans(), opt);
    for (Index e = 0; e < m.n_elements(); ++e) worst_sigma = std::max(worst_sigma, max_abs(sig.at(e)));
    for (Index n = 0; n < m.n_nodes(); ++n) worst_f = std::max(worst_f, f.at(n).cwiseAbs().maxCoeff());
    worst_energy = std::max(worst_energy, res.strain_energy_J);
  }
  // Positions near 300 m carry ~3e-14 m of representation error: strains ~1e-13 at most.
  std::printf("[rotation] max |sigma| / E = %.2e, max |f| / (E h^2) = %.2e, max energy / (E V) = %.2e\n",
              worst_sigma / E_young, worst_f / E_young, worst_energy / (E_young * 8.0));
  EXPECT_LT(worst_sigma, 1e-11 * E_young);
  EXPECT_LT(worst_f, 1e-11 * E_young);
  EXPECT_LT(worst_energy, 1e-20 * E_young * 8.0);
}

TEST(Hex8, StretchedThenRotatedKeepsSAndRotatesCauchy) {
  Mesh m = distorted_patch_mesh();
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  Eigen::Matrix3d F0;
  F0 << 1.002, 0.0005, 0.0, 0.0, 0.999, 0.0003, 0.0001, 0.0, 1.001;
  const Eigen::Matrix3d R = rotation(Eigen::Vector3d(1, 2, 3), 1.3);

  auto evaluate = [&](const Eigen::Matrix3d& A, Forces& f, Cauchy& sig) {
    map_affine(m, A);
    Hex8ForceOptions opt;
    opt.cauchy = sig.spans();
    return internal_forces(ref, m.conn, mat, {0, m.n_elements()}, m.cur(), f.spans(), opt);
  };
  Forces f0(m.n_nodes()), f1(m.n_nodes());
  Cauchy s0(m.n_elements()), s1(m.n_elements());
  const Hex8ForceResult r0 = evaluate(F0, f0, s0);
  std::vector<Eigen::Matrix3d> S0;
  for (Index e = 0; e < m.n_elements(); ++e)
    for (int g = 0; g < kHex8Gauss; ++g) S0.push_back(point_state(ref, m.conn, mat, m.cur(), e, g).S);
  const Hex8ForceResult r1 = evaluate(R * F0, f1, s1);

  const double s_scale = max_abs(analytic_S(F0, lame(10e9, 0.25)));
  std::size_t k = 0;
  for (Index e = 0; e < m.n_elements(); ++e) {
    for (int g = 0; g < kHex8Gauss; ++g, ++k)
      EXPECT_LT(max_abs(point_state(ref, m.conn, mat, m.cur(), e, g).S - S0[k]), 1e-9 * s_scale);
    EXPECT_LT(max_abs(s1.at(e) - R * s0.at(e) * R.transpose()), 1e-9 * s_scale) << "e " << e;
  }
  double f_scale = 0;
  for (Index n = 0; n < m.n_nodes(); ++n) f_scale = std::max(f_scale, f0.at(n).cwiseAbs().maxCoeff());
  for (Index n = 0; n < m.n_nodes(); ++n) EXPECT_LT((f1.at(n) - R * f0.at(n)).cwiseAbs().maxCoeff(), 1e-9 * f_scale);
  EXPECT_NEAR(r1.strain_energy_J, r0.strain_energy_J, 1e-9 * r0.strain_energy_J);
}

// ---- energy, mass -------------------------------------------------------------------------

TEST(Hex8, StrainEnergyOfUniformStretchIsPsiTimesVolume) {
  Mesh m = distorted_single();
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  const Eigen::Matrix3d F = Eigen::Vector3d(1.1, 0.95, 1.02).asDiagonal();
  map_affine(m, F);
  Forces f(m.n_nodes());
  const Hex8ForceResult res = internal_forces(ref, m.conn, mat, {0, 1}, m.cur(), f.spans());
  double mass[8], V0 = 0;
  independent_mass_and_volume(m, 0, 1.0, mass, V0);
  const double expected = analytic_psi(F, lame(10e9, 0.25)) * V0;
  EXPECT_NEAR(res.strain_energy_J, expected, 1e-12 * expected);
}

TEST(Hex8, LumpedMassIsExactForDistortedElement) {
  const Mesh m = distorted_single();
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  std::vector<double> mass(8, 0.0);
  lumped_mass(ref, m.conn, mat, {0, 1}, mass);
  double expected[8], V = 0;
  independent_mass_and_volume(m, 0, 2500.0, expected, V);
  double total = 0;
  for (std::size_t a = 0; a < 8; ++a) {
    const auto n = static_cast<std::size_t>(m.conn[a]);
    EXPECT_NEAR(mass[n], expected[a], 1e-13 * 2500.0 * V) << "local node " << a;
    EXPECT_GT(mass[n], 0.0);
    total += mass[n];
  }
  EXPECT_NEAR(total, 2500.0 * V, 1e-13 * 2500.0 * V);
}

TEST(Hex8, LumpedMassOfParallelepipedIsEighthPerNode) {
  Mesh m = box_mesh(1, 1.0);
  Eigen::Matrix3d A;
  A << 2.0, 0.3, -0.2, 0.1, 1.5, 0.4, -0.3, 0.2, 1.2;
  map_affine(m, A);
  m.X = m.x, m.Y = m.y, m.Z = m.z;
  const Hex8Reference ref(m.ref(), m.conn);
  std::vector<double> mass(8, 0.0);
  lumped_mass(ref, m.conn, rock(), {0, 1}, mass);
  for (double ma : mass) EXPECT_NEAR(ma, 2500.0 * A.determinant() / 8, 1e-12 * 2500.0);
}

// ---- inverted elements --------------------------------------------------------------------

TEST(Hex8, InvertedElementsAreCountedWithFirstId) {
  // Three disjoint unit cubes at x = 0, 2, 4.
  Mesh m;
  const Mesh one = box_mesh(1, 1.0);
  for (Index e = 0; e < 3; ++e) {
    for (std::size_t n = 0; n < 8; ++n) {
      m.X.push_back(one.X[n] + 2.0 * static_cast<double>(e)), m.Y.push_back(one.Y[n]), m.Z.push_back(one.Z[n]);
      m.conn.push_back(8 * e + one.conn[n]);
    }
  }
  m.set_current_to_reference();
  const Hex8Reference ref(m.ref(), m.conn);
  const StVenantKirchhoff mat = rock();
  auto run = [&](ElementRange r) {
    Forces f(m.n_nodes());
    return internal_forces(ref, m.conn, mat, r, m.cur(), f.spans());
  };
  EXPECT_EQ(run({0, 3}).n_inverted, 0);
  EXPECT_EQ(run({0, 3}).first_inverted, -1);
  for (std::size_t n = 12; n < 16; ++n) m.z[n] = -0.5;  // element 1: top face pushed through the bottom
  Hex8ForceResult r = run({0, 3});
  EXPECT_EQ(r.n_inverted, 1);
  EXPECT_EQ(r.first_inverted, 1);
  // One corner pushed through the opposite bottom corner (element 2, node (5, 1, 1) = id 23).
  m.x[23] = 4.1, m.y[23] = 0.1, m.z[23] = -0.8;
  r = run({0, 3});
  EXPECT_EQ(r.n_inverted, 2);
  EXPECT_EQ(r.first_inverted, 1);
  r = run({2, 3});
  EXPECT_EQ(r.n_inverted, 1);
  EXPECT_EQ(r.first_inverted, 2);
  Hex8ForceResult merged = run({2, 3});
  merged.merge(run({0, 2}));
  EXPECT_EQ(merged.n_inverted, 2);
  EXPECT_EQ(merged.first_inverted, 1);
}

// ---- bulk viscosity -----------------------------------------------------------------------

TEST(Hex8, BulkViscosityOfUniformCompressionIsAnalytic) {
  // Unit cube at rest shape, v = −r (x − c): tr D = −3r exactly for any trilinear element.
  Mesh m = box_mesh(1, 1.0);
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  const double r = 50.0;  // 1/s
  std::vector<double> vx(8), vy(8), vz(8);
  auto set_velocity = [&](double rate) {
    for (std::size_t n = 0; n < 8; ++n) vx[n] = -rate * (m.x[n] - 0.5), vy[n] = -rate * (m.y[n] - 0.5),
                                          vz[n] = -rate * (m.z[n] - 0.5);
  };
  set_velocity(r);
  Hex8ForceOptions opt;
  opt.bulk_viscosity = BulkViscosity{};
  opt.v = {vx, vy, vz};
  Forces f(8);
  Hex8ForceResult res = internal_forces(ref, m.conn, mat, {0, 1}, m.cur(), f.spans(), opt);
  const double c_d = std::sqrt(12e9 / 2500.0), L = 1.0, rate = -3 * r;
  const double q = 2500.0 * L * (1.2 * L * rate * rate - 0.06 * c_d * rate);
  EXPECT_NEAR(res.bulk_viscosity_power_W, q * 3 * r * 1.0, 1e-12 * q * 3 * r);
  EXPECT_NEAR(res.max_damping_ratio, 0.06 + 1.2 * L * 3 * r / c_d, 1e-14);
  // Every node: −q ∫∂Ω N_a n dA = −q/4 Σ (outward normals of its three faces), e.g. node
  // (1,1,1) (id 7) gets −q/4 (1, 1, 1). The elastic part is round-off (x = X).
  for (std::size_t n = 0; n < 8; ++n) {
    const Eigen::Vector3d outward(2 * m.X[n] - 1, 2 * m.Y[n] - 1, 2 * m.Z[n] - 1);
    EXPECT_LT((f.at(static_cast<Index>(n)) + q / 4 * outward).cwiseAbs().maxCoeff(), 1e-12 * q) << "node " << n;
  }
  // Expansion: no bulk viscosity, only round-off elastic forces (~1e-16 E h²).
  set_velocity(-r);
  Forces f2(8);
  res = internal_forces(ref, m.conn, mat, {0, 1}, m.cur(), f2.spans(), opt);
  EXPECT_EQ(res.bulk_viscosity_power_W, 0.0);
  EXPECT_EQ(res.max_damping_ratio, 0.0);
  EXPECT_LT(f2.at(7).cwiseAbs().maxCoeff(), 1e-14 * 10e9);
}

TEST(Hex8, BulkViscosityPowerEqualsForceTimesVelocityOnDistortedElement) {
  Mesh m = distorted_single();
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  Eigen::Matrix3d A;
  A << 0.98, 0.02, 0.0, -0.01, 1.01, 0.03, 0.0, 0.01, 0.97;
  map_affine(m, A);
  std::vector<double> vx(8), vy(8), vz(8);
  const double v[8][3] = {{3, -1, 2}, {-4, 2, 1}, {-2, -3, 0}, {1, -2, -3}, {2, 1, -4}, {-3, 2, -2}, {-1, -4, -1}, {2, 3, -2}};
  for (std::size_t a = 0; a < 8; ++a) vx[a] = v[a][0], vy[a] = v[a][1], vz[a] = v[a][2];
  Forces fe(8), fq(8);
  const Hex8ForceResult r0 = internal_forces(ref, m.conn, mat, {0, 1}, m.cur(), fe.spans());
  Hex8ForceOptions opt;
  opt.bulk_viscosity = BulkViscosity{};
  opt.v = {vx, vy, vz};
  const Hex8ForceResult r1 = internal_forces(ref, m.conn, mat, {0, 1}, m.cur(), fq.spans(), opt);
  double power = 0;  // power of the viscous part of the internal force
  for (Index a = 0; a < 8; ++a) {
    const auto i = static_cast<std::size_t>(a);
    power += (fq.at(a) - fe.at(a)).dot(Eigen::Vector3d(vx[i], vy[i], vz[i]));
  }
  ASSERT_GT(r1.bulk_viscosity_power_W, 0.0) << "this velocity field must compress the element";
  EXPECT_NEAR(power, r1.bulk_viscosity_power_W, 1e-6 * r1.bulk_viscosity_power_W);
  EXPECT_EQ(r0.bulk_viscosity_power_W, 0.0);
}

// ---- instruction-set variants ---------------------------------------------------------------

// The kernel's SSE2, AVX2 and AVX-512F builds perform the same IEEE operations in the same order
// (no FMA contraction, no reassociation), so they must agree bit for bit on every output: forces,
// strain energy, bulk-viscosity power and damping ratio, Cauchy stress, the inverted count. The
// mesh is distorted (no symmetry to hide a lane mix-up), compressed and spinning, with one element
// inverted; 27 elements do not divide evenly by any vector width.
TEST(Hex8, InstructionSetVariantsAgreeBitForBit) {
  Mesh m = box_mesh(3, 0.7);
  unsigned seed = 12345u;
  auto rnd = [&seed] {  // in [-1, 1)
    seed = seed * 1664525u + 1013904223u;
    return double(seed >> 8) / double(1u << 23) - 1.0;
  };
  for (std::size_t n = 0; n < m.X.size(); ++n) m.X[n] += 0.08 * rnd(), m.Y[n] += 0.08 * rnd(), m.Z[n] += 0.08 * rnd();
  m.set_current_to_reference();
  for (std::size_t n = 0; n < m.X.size(); ++n) m.x[n] += 0.03 * rnd() + 0.01 * m.Y[n], m.z[n] -= 0.02 * m.Z[n];
  m.x[m.conn[13 * 8 + 6]] = m.X[m.conn[13 * 8]] - 1.5;  // fold the middle element (and its neighbours): inverted
  const std::size_t nn = m.X.size();
  std::vector<double> vx(nn), vy(nn), vz(nn);
  for (std::size_t n = 0; n < nn; ++n) vx[n] = -2.0 * m.X[n] + rnd(), vy[n] = 3.0 * m.Z[n] - m.Y[n], vz[n] = -m.Z[n] + rnd();
  const Hex8Reference ref(m.ref(), m.conn);
  const StVenantKirchhoff mat = rock();

  struct Out {
    Forces f;
    Cauchy c;
    Hex8ForceResult r;
  };
  auto run = [&](Hex8Isa isa) {
    Out o{Forces(m.n_nodes()), Cauchy(m.n_elements()), {}};
    Hex8ForceOptions opt;
    opt.isa = isa;
    opt.bulk_viscosity = BulkViscosity{};
    opt.v = {vx, vy, vz};
    opt.cauchy = {o.c.xx, o.c.yy, o.c.zz, o.c.xy, o.c.yz, o.c.zx};
    o.r = internal_forces(ref, m.conn, mat, {0, m.n_elements()}, m.cur(), o.f.spans(), opt);
    return o;
  };
  const Out base = run(Hex8Isa::baseline);
  ASSERT_GE(base.r.n_inverted, 1);
  ASSERT_GT(base.r.bulk_viscosity_power_W, 0.0);
  int compared = 0;
  for (Hex8Isa isa : {Hex8Isa::avx2, Hex8Isa::avx512, Hex8Isa::automatic}) {
    if (!hex8_isa_available(isa)) continue;
    const Out o = run(isa);
    SCOPED_TRACE(hex8_isa_name(isa));
    ++compared;
    for (std::size_t n = 0; n < nn; ++n) {
      ASSERT_EQ(o.f.x[n], base.f.x[n]) << "node " << n;
      ASSERT_EQ(o.f.y[n], base.f.y[n]) << "node " << n;
      ASSERT_EQ(o.f.z[n], base.f.z[n]) << "node " << n;
    }
    for (std::size_t e = 0; e < std::size_t(m.n_elements()); ++e) {
      if (std::isnan(base.c.xx[e])) {
        EXPECT_TRUE(std::isnan(o.c.xx[e])) << "element " << e;
        continue;
      }
      EXPECT_EQ(o.c.xx[e], base.c.xx[e]);
      EXPECT_EQ(o.c.yy[e], base.c.yy[e]);
      EXPECT_EQ(o.c.zz[e], base.c.zz[e]);
      EXPECT_EQ(o.c.xy[e], base.c.xy[e]);
      EXPECT_EQ(o.c.yz[e], base.c.yz[e]);
      EXPECT_EQ(o.c.zx[e], base.c.zx[e]);
    }
    EXPECT_EQ(o.r.strain_energy_J, base.r.strain_energy_J);
    EXPECT_EQ(o.r.bulk_viscosity_power_W, base.r.bulk_viscosity_power_W);
    EXPECT_EQ(o.r.max_damping_ratio, base.r.max_damping_ratio);
    EXPECT_EQ(o.r.n_inverted, base.r.n_inverted);
    EXPECT_EQ(o.r.first_inverted, base.r.first_inverted);
  }
  std::printf("compared %d variant(s) against the baseline; automatic = %s\n", compared, hex8_isa_name(Hex8Isa::automatic));
  EXPECT_GE(compared, 1);
}

// ---- stiffness and stable step ------------------------------------------------------------

// Internal-force tangent at the reference state by central differences of internal_forces: an
// independent route to K (St VK forces are cubic in u, so the error is O(h²)).
Eigen::MatrixXd finite_difference_tangent(Mesh m, const Hex8Reference& ref, const StVenantKirchhoff& mat) {
  const Index nd = 3 * m.n_nodes();
  Eigen::MatrixXd K(nd, nd);
  const double h = 1e-6;  // m
  for (Index d = 0; d < nd; ++d) {
    std::vector<double>* comp[3] = {&m.x, &m.y, &m.z};
    double& xd = (*comp[d % 3])[static_cast<std::size_t>(d / 3)];
    const double x0 = xd;
    Forces fp(m.n_nodes()), fm(m.n_nodes());
    xd = x0 + h;
    internal_forces(ref, m.conn, mat, {0, m.n_elements()}, m.cur(), fp.spans());
    xd = x0 - h;
    internal_forces(ref, m.conn, mat, {0, m.n_elements()}, m.cur(), fm.spans());
    xd = x0;
    for (Index n = 0; n < m.n_nodes(); ++n) K.block<3, 1>(3 * n, d) = (fp.at(n) - fm.at(n)) / (2 * h);
  }
  return K;
}

Eigen::MatrixXd assemble_stiffness(const Mesh& m, const Hex8Reference& ref, const StVenantKirchhoff& mat) {
  const Index nd = 3 * m.n_nodes();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nd, nd);
  for (Index e = 0; e < m.n_elements(); ++e) {
    const Eigen::Matrix<double, 24, 24> Ke = element_stiffness(ref, mat, e);
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b)
        K.block<3, 3>(3 * m.conn[static_cast<std::size_t>(8 * e + a)], 3 * m.conn[static_cast<std::size_t>(8 * e + b)]) +=
            Ke.block<3, 3>(3 * a, 3 * b);
  }
  return K;
}

// True ω_max² of the lumped system: largest eigenvalue of M^(-1/2) K M^(-1/2).
double omega_max_squared(const Eigen::MatrixXd& K, const std::vector<double>& mass) {
  Eigen::VectorXd s(K.rows());
  for (Index d = 0; d < K.rows(); ++d) s(d) = 1 / std::sqrt(mass[static_cast<std::size_t>(d / 3)]);
  const Eigen::MatrixXd H = s.asDiagonal() * K * s.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(H, Eigen::EigenvaluesOnly);
  return es.eigenvalues().maxCoeff();
}

TEST(Hex8, ElementStiffnessMatchesTangentOfInternalForces) {
  Mesh m = distorted_single();
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  const Eigen::MatrixXd Kfd = finite_difference_tangent(m, ref, mat);
  const Eigen::MatrixXd K = assemble_stiffness(m, ref, mat);  // global node order, like Kfd
  EXPECT_LT(max_abs(K - Kfd), 1e-6 * max_abs(K));
  EXPECT_LT(max_abs(K - K.transpose()), 1e-12 * max_abs(K));
  // Exactly six rigid-body modes, the rest positive (full integration: no hourglass modes).
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(K, Eigen::EigenvaluesOnly);
  const Eigen::VectorXd ev = es.eigenvalues();
  for (int i = 0; i < 6; ++i) EXPECT_LT(std::abs(ev(i)), 1e-10 * ev(23)) << "mode " << i;
  EXPECT_GT(ev(6), 1e-3 * ev(23));
}

struct StepBounds {
  double true_dt, block_dt, row_dt;
};
StepBounds step_bounds(const Mesh& m, const StVenantKirchhoff& mat, const char* label, double L) {
  const Hex8Reference ref(m.ref(), m.conn);
  std::vector<double> mass(static_cast<std::size_t>(m.n_nodes()), 0.0);
  lumped_mass(ref, m.conn, mat, {0, m.n_elements()}, mass);
  const double omega2 = omega_max_squared(assemble_stiffness(m, ref, mat), mass);
  StepBounds b{2 / std::sqrt(omega2), 0, 0};
  for (GershgorinForm form : {GershgorinForm::block, GershgorinForm::row_sum}) {
    std::vector<double> g(mass.size(), 0.0);
    accumulate_gershgorin(ref, m.conn, mat, {0, m.n_elements()}, g, form);
    Index who = -2;
    const double dt = stable_step_from_gershgorin(mass, g, &who);
    EXPECT_GE(who, 0);
    (form == GershgorinForm::block ? b.block_dt : b.row_dt) = dt;
  }
  const double unit = L / mat.dilatational_wave_speed_m_s();
  std::printf("[%s] true limit 2/w_max = %.4f L/c_d; Gershgorin block %.4f L/c_d (ratio %.3f), "
              "row_sum %.4f L/c_d (ratio %.3f)\n",
              label, b.true_dt / unit, b.block_dt / unit, b.block_dt / b.true_dt, b.row_dt / unit,
              b.row_dt / b.true_dt);
  EXPECT_LE(b.block_dt, b.true_dt * (1 + 1e-12)) << label;
  EXPECT_LE(b.row_dt, b.true_dt * (1 + 1e-12)) << label;
  return b;
}

TEST(Hex8, GershgorinBoundIsSafeForSingleFreeElement) {
  const double L = 2.5;  // m, the k = 9 block of the study
  const StepBounds b = step_bounds(box_mesh(1, L), rock(), "1 free element", L);
  const double unit = L / rock().dilatational_wave_speed_m_s();
  EXPECT_GE(b.true_dt / unit, 0.70);  // DESIGN.md §2.5: ≈ 0.78 L/c_d
  EXPECT_LE(b.true_dt / unit, 0.85);
  EXPECT_GE(b.block_dt / b.true_dt, 0.5);  // not uselessly pessimistic
}

TEST(Hex8, GershgorinBoundIsSafeForMeshes) {
  const double L = 1.0;
  const StVenantKirchhoff mat = rock();
  step_bounds(box_mesh(3, L), mat, "3x3x3 mesh", L);
  const StepBounds d = step_bounds(distorted_patch_mesh(), mat, "2x2x2 distorted", L);
  EXPECT_GE(d.block_dt / d.true_dt, 0.4);
  const StVenantKirchhoff glass = StVenantKirchhoff::from_young_poisson(78.5e9, 0.3, 1800.0);
  step_bounds(box_mesh(3, 0.02), glass, "3x3x3 glass", 0.02);
}

TEST(Hex8, GershgorinBlockFormStaysSafeWithSpringsInRotatedFrame) {
  // Rotated element (tangent Q K Qᵀ) plus a ground spring k n nᵀ at each node, n in the current
  // frame; the springs add λ_max(k n nᵀ) = k to g. The block form must bound ω_max for every
  // rotation; the row-sum form is reported only (it is frame-dependent).
  const Mesh m = box_mesh(1, 1.0);
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  std::vector<double> mass(8, 0.0), g_block(8, 0.0), g_row(8, 0.0);
  lumped_mass(ref, m.conn, mat, {0, 1}, mass);
  accumulate_gershgorin(ref, m.conn, mat, {0, 1}, g_block, GershgorinForm::block);
  accumulate_gershgorin(ref, m.conn, mat, {0, 1}, g_row, GershgorinForm::row_sum);
  const Eigen::MatrixXd K = element_stiffness(ref, mat, 0);
  const double k = 0.5 * K.diagonal().maxCoeff();
  int row_unsafe = 0;
  double worst_block = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const double t = 0.37 * trial;
    const Eigen::Matrix3d R = rotation(Eigen::Vector3d(std::sin(t), std::cos(2 * t), 0.5), 0.9 + t);
    Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(24, 24);
    for (int a = 0; a < 8; ++a) Q.block<3, 3>(3 * a, 3 * a) = R;
    Eigen::MatrixXd Kt = Q * K * Q.transpose();
    std::vector<double> gb = g_block, gr = g_row;
    for (int a = 0; a < 8; ++a) {
      const Eigen::Vector3d n = Eigen::Vector3d(1.0 + a, std::sin(a + t), std::cos(3 * a * t)).normalized();
      Kt.block<3, 3>(3 * a, 3 * a) += k * n * n.transpose();
      gb[static_cast<std::size_t>(a)] += k;
      gr[static_cast<std::size_t>(a)] += k * n.cwiseAbs().maxCoeff() * n.cwiseAbs().sum();
    }
    const double dt_true = 2 / std::sqrt(omega_max_squared(Kt, mass));
    const double dt_block = stable_step_from_gershgorin(mass, gb);
    const double dt_row = stable_step_from_gershgorin(mass, gr);
    EXPECT_LE(dt_block, dt_true * (1 + 1e-12)) << "trial " << trial;
    worst_block = std::max(worst_block, dt_block / dt_true);
    if (dt_row > dt_true * (1 + 1e-12)) ++row_unsafe;
  }
  std::printf("[rotated + springs] block form: max dt_G/dt_true = %.3f; row_sum form unsafe in %d of 50 "
              "rotations\n",
              worst_block, row_unsafe);
}

TEST(Hex8, StableStepReportsTheLimitingNode) {
  const std::vector<double> mass = {1.0, 2.0, 0.5, 3.0};
  const std::vector<double> g = {0.0, 8.0, 8.0, 1.0};  // node 0 has no stiffness
  Index who = -2;
  EXPECT_DOUBLE_EQ(stable_step_from_gershgorin(mass, g, &who), 2 * std::sqrt(0.5 / 8.0));
  EXPECT_EQ(who, 2);
  const std::vector<double> none = {0.0, 0.0, 0.0, 0.0};
  EXPECT_TRUE(std::isinf(stable_step_from_gershgorin(mass, none, &who)));
  EXPECT_EQ(who, -1);
}

// Central differences on a free element from a random small displacement, v(0) = 0: returns
// max |u| / |u0| over the run.
double central_difference_growth(double dt, int steps) {
  const double L = 1.0;
  Mesh m = box_mesh(1, L);
  const StVenantKirchhoff mat = rock();
  const Hex8Reference ref(m.ref(), m.conn);
  std::vector<double> mass(8, 0.0);
  lumped_mass(ref, m.conn, mat, {0, 1}, mass);
  const double u0 = 1e-7 * L;
  Eigen::Matrix<double, 24, 1> u = u0 * Eigen::Matrix<double, 24, 1>::Random();
  Eigen::Matrix<double, 24, 1> v = Eigen::Matrix<double, 24, 1>::Zero();
  const double start = u.cwiseAbs().maxCoeff();
  double growth = 1;
  for (int s = 0; s < steps; ++s) {
    for (std::size_t n = 0; n < 8; ++n)
      m.x[n] = m.X[n] + u(3 * static_cast<Index>(n)), m.y[n] = m.Y[n] + u(3 * static_cast<Index>(n) + 1),
      m.z[n] = m.Z[n] + u(3 * static_cast<Index>(n) + 2);
    Forces f(8);
    internal_forces(ref, m.conn, mat, {0, 1}, m.cur(), f.spans());
    for (Index n = 0; n < 8; ++n) v.segment<3>(3 * n) -= dt * f.at(n) / mass[static_cast<std::size_t>(n)];
    u += dt * v;
    growth = std::max(growth, u.cwiseAbs().maxCoeff() / start);
    if (growth > 1e6) break;
  }
  return growth;
}

TEST(Hex8, CentralDifferenceIsStableAtTheBoundAndNotBeyondTheTrueLimit) {
  const double L = 1.0;
  const StepBounds b = step_bounds(box_mesh(1, L), rock(), "1 free element, L = 1 m", L);
  // The bound itself (safety factor 1) must be stable; just above the true limit must not be.
  const double stable = central_difference_growth(b.block_dt, 20000);
  const double stable_row = central_difference_growth(b.row_dt, 20000);
  const double unstable = central_difference_growth(1.02 * b.true_dt, 2000);
  std::printf("[central difference] growth of max|u| at dt_G(block): %.2f, at dt_G(row_sum): %.2f, "
              "at 1.02 dt_true: %.2e\n",
              stable, stable_row, unstable);
  EXPECT_LT(stable_row, 10.0);
  EXPECT_LT(stable, 10.0);
  EXPECT_GT(unstable, 1e6);
}

}  // namespace
}  // namespace rb::lagrange
