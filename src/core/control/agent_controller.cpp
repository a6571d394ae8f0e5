// The library's instantiation of AgentController: the paper's 3-DOF arm on its translational task.

#include "coop/core/control/agent_controller.hxx"

namespace coop {

template class AgentController<3>;

}  // namespace coop
