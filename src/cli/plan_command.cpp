// Placeholder: the plan subcommand group is being written (see the open issues).
#include "cli/command.hpp"

namespace baustelle::cli {

void addPlanCommand(CLI::App& /*app*/, int* /*exit_code*/) {}

}  // namespace baustelle::cli
