#include "apps/Commands.hpp"

namespace femxdem::apps {
void addRevCommands(CLI::App& root) { (void)root; }
} // namespace femxdem::apps
