// Where a solve's wall-clock time goes (SolverOptions::profile): the solver, the NLP and
// the KKT system time their own calls by category, each category's time exclusive of the
// categories timed inside it (the line search less the rows it evaluates).
#pragma once

#include <array>
#include <chrono>

namespace dmoc::planner {

enum class ProfileCategory {
  dynamics_values,    ///< equality rows: the dynamics (10), (16), (17) or collocation, ends
  dynamics_jacobian,  ///< their Jacobian
  dynamics_hessian,   ///< their multiplier-weighted Hessian, with the cost's
  terrain_rows,       ///< terrain and midpoint-terrain rows, every pass
  other_rows,         ///< every other inequality row, every pass
  cost,               ///< the cost (18) and its gradient
  assembly,           ///< the KKT matrix from the Hessian, Jacobian and barrier diagonals
  factorization,      ///< LDL^T, inertia corrections included
  solves,             ///< triangular solves and iterative refinement
  line_search,        ///< the filter line search and restoration, less what they evaluate
  count
};
inline constexpr int kProfileCategories = static_cast<int>(ProfileCategory::count);
const char* to_string(ProfileCategory category);

struct SolveProfile {
  std::array<double, kProfileCategories> seconds{};
  double& operator[](ProfileCategory c) { return seconds[static_cast<int>(c)]; }
  double operator[](ProfileCategory c) const { return seconds[static_cast<int>(c)]; }
  double sum() const {
    double total = 0.0;
    for (double s : seconds)
      total += s;
    return total;
  }
  void clear() { seconds.fill(0.0); }
};

/// Adds the time from construction to destruction, less what categories timed inside it
/// added meanwhile, to (*profile)[category]. With a null profile it reads no clock.
class ProfileScope {
 public:
  ProfileScope(SolveProfile* profile, ProfileCategory category)
      : profile_(profile), category_(category) {
    if (!profile_) return;
    nested_before_ = profile_->sum();
    start_ = std::chrono::steady_clock::now();
  }
  ~ProfileScope() {
    if (!profile_) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const double nested = profile_->sum() - nested_before_;
    (*profile_)[category_] += elapsed - nested;
  }
  ProfileScope(const ProfileScope&) = delete;
  ProfileScope& operator=(const ProfileScope&) = delete;

 private:
  SolveProfile* profile_;
  ProfileCategory category_;
  double nested_before_ = 0.0;
  std::chrono::steady_clock::time_point start_{};
};

}  // namespace dmoc::planner
