// The library's instantiation of CooperativePlant: the paper's 3-DOF arms.

#include "coop/core/sim/cooperative_plant.hxx"

namespace coop {

template class CooperativePlant<3>;

}  // namespace coop
