#pragma once
// The control laws an agent can run, declared once. A row gives the law's word in a scenario's
// `controller`, where its reference comes from and what it asks of the graph; the law's step is
// one alternative of ControlLawStep, beside the table. The scenario schema's choices, the graph
// checks of the scenario loader and of AgentController, and the agent's step are all made from
// them, so a new law is a row, an alternative and a case here (README, "Extending").

#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include "coop/core/control/admittance.hpp"
#include "coop/core/control/impedance.hpp"
#include "coop/core/control/ntsm.hpp"
#include "coop/core/model/task_space.hpp"

namespace coop {

enum class ControlLaw { kAdmittanceNtsm, kImpedance };

struct ControlLawRow {
  ControlLaw id;
  const char* name;  // the scenario's `controller` word
  const char* description;
  /// true: the reference is the admittance's output over the graph (Eq. 5); false: the leader's
  /// desired grasp state as it is.
  bool shapes_reference_by_admittance;
  /// The law tracks the leader's trajectory directly, so every agent needs b_i > 0 and no
  /// neighbours.
  bool tracks_the_leader_only;
};

/// Every law, in the order the scenario lists its words.
const std::vector<ControlLawRow>& controlLawRows();
const ControlLawRow& controlLawRow(ControlLaw law);
/// The rows' names, nullptr-terminated, for the scenario schema's `controller` row.
const char* const* controlLawNames();
/// A law's position in controlLawRows(), and the law at a position: the schema's enum row reads
/// and writes the position.
int controlLawIndex(ControlLaw law);
ControlLaw controlLawAt(int index);

/// Why an agent with `leader_weight` (b_i) and `has_neighbour` cannot run `law`; empty when it
/// can.
std::string controlLawGraphProblem(ControlLaw law, double leader_weight, bool has_neighbour);

/// What a law's step needs, besides the task-space dynamics: the gains of the scenario.
struct ControlLawGains {
  AdmittanceGains admittance;
  NtsmGains ntsm;
};

/// One agent's task-space law: u_i from the dynamics, the tip's state, the reference, h_e and the
/// load feed-forward, all in the arm's base frame. Holds the chosen law's controller by value (no
/// heap); the step allocates nothing.
template <int TaskDim>
class ControlLawStep {
 public:
  using Vector = TaskVector<TaskDim>;

  /// Throws std::invalid_argument for gains the law refuses.
  ControlLawStep(ControlLaw law, const ControlLawGains& gains) : law_(make(law, gains)) {}

  Vector computeInput(const TaskSpaceTerms<TaskDim>& dynamics, const CartesianState& actual,
                      const CartesianState& reference, const Vector& external_wrench,
                      const Vector& feedforward) noexcept {
    struct Visit {
      const TaskSpaceTerms<TaskDim>& dynamics;
      const CartesianState& actual;
      const CartesianState& reference;
      const Vector& external_wrench;
      const Vector& feedforward;
      // NTSM rejects h_e as a disturbance: the admittance has already shaped the reference by it.
      Vector operator()(NtsmController<TaskDim>& c) const noexcept {
        return c.computeInput(dynamics, actual, reference, feedforward);
      }
      Vector operator()(ImpedanceController<TaskDim>& c) const noexcept {
        return c.computeInput(dynamics, actual, reference, external_wrench, feedforward);
      }
    };
    return std::visit(Visit{dynamics, actual, reference, external_wrench, feedforward}, law_);
  }

 private:
  using Alternatives = std::variant<NtsmController<TaskDim>, ImpedanceController<TaskDim>>;

  static Alternatives make(ControlLaw law, const ControlLawGains& gains) {
    switch (law) {
      case ControlLaw::kImpedance:
        return ImpedanceController<TaskDim>(gains.admittance);
      case ControlLaw::kAdmittanceNtsm:
        break;
    }
    return NtsmController<TaskDim>(gains.ntsm);
  }

  Alternatives law_;
};

}  // namespace coop
