#include "prescient/qp/status.hpp"

namespace prescient::qp {

const char* toString(Status status) noexcept {
  switch (status) {
    case Status::kOptimal:
      return "optimal";
    case Status::kInfeasible:
      return "infeasible";
    case Status::kIterationLimit:
      return "iteration_limit";
    case Status::kNumericalFailure:
      return "numerical_failure";
    case Status::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

}  // namespace prescient::qp
