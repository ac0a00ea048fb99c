#include "apps/Commands.hpp"

namespace femxdem::apps {
void addFemCommands(CLI::App& root) { (void)root; }
} // namespace femxdem::apps
