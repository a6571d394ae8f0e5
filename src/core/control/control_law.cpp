#include "coop/core/control/control_law.hpp"

#include <stdexcept>

namespace coop {

const std::vector<ControlLawRow>& controlLawRows() {
  static const std::vector<ControlLawRow> rows = {
      {ControlLaw::kAdmittanceNtsm, "admittance_ntsm",
       "the paper's law: admittance over the graph (Eq. 5), NTSM tracking of its reference (Eq. 8)",
       true, false},
      {ControlLaw::kImpedance, "impedance",
       "the baseline of section IV.B: impedance around the leader's trajectory, same M, D, K",
       false, true},
  };
  return rows;
}

int controlLawIndex(ControlLaw law) {
  const std::vector<ControlLawRow>& rows = controlLawRows();
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].id == law) {
      return static_cast<int>(k);
    }
  }
  throw std::logic_error("a control law without a row");
}

ControlLaw controlLawAt(int index) {
  return controlLawRows().at(static_cast<std::size_t>(index)).id;
}

const ControlLawRow& controlLawRow(ControlLaw law) {
  return controlLawRows()[static_cast<std::size_t>(controlLawIndex(law))];
}

const char* const* controlLawNames() {
  static const std::vector<const char*> names = [] {
    std::vector<const char*> n;
    for (const ControlLawRow& row : controlLawRows()) {
      n.push_back(row.name);
    }
    n.push_back(nullptr);
    return n;
  }();
  return names.data();
}

std::string controlLawGraphProblem(ControlLaw law, double leader_weight, bool has_neighbour) {
  const ControlLawRow& row = controlLawRow(law);
  if (row.tracks_the_leader_only && (leader_weight <= 0.0 || has_neighbour)) {
    return std::string("the ") + row.name +
           " controller tracks the leader's trajectory directly, so it needs leader weight "
           "b_i > 0 and no neighbours";
  }
  return "";
}

}  // namespace coop
