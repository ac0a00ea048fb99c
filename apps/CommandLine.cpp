// The femxdem command line, parsed and run in this process: main() and the Python
// module's fem_solve / fem_biaxial / Rev calls go through it (apps/CommandLine.hpp).
#include "apps/CommandLine.hpp"

#include "apps/BuildInfo.hpp"
#include "apps/Commands.hpp"
#include "coupling/Communicator.hpp"

#include <Kokkos_Core.hpp>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

// Exit codes (docs/errors.md): 1 a command's error, 2 the command line or config file.
constexpr int kUsageError = 2;

// `femxdem run FILE.toml`: the file names the command by its table, e.g. [fem.biaxial]
// or [rev.prepare], and holds its options; this becomes `femxdem --config FILE fem
// biaxial`, so CLI11's own TOML reader checks every option. Exactly one command table is
// allowed. (toml++ would parse the file, but it does not compile under nvcc, which builds
// every file of the Cuda build.)
// What CLI11's TOML reader lets pass and a user would not mean: a string without its closing
// quote, a key given twice in one table, a line that is no `key = value`, `[table]` or
// comment. Checked before CLI11 reads the file; names the file and the line.
void checkConfigFile(const std::string& file) {
  if (std::filesystem::is_directory(file))
    throw std::runtime_error("config '" + file + "' is a folder, not a TOML file");
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open config file '" + file + "'");
  const std::regex header(R"(^\s*\[\s*([A-Za-z0-9_.-]+)\s*\]\s*$)");
  const std::regex keyValue(R"(^\s*([A-Za-z0-9_-]+)\s*=\s*(\S.*?)\s*$)");
  std::map<std::string, int> seen; // "table.key" -> line
  std::string table, line;
  int lineNo = 0, arrayDepth = 0;
  auto where = [&]() { return "config '" + file + "' line " + std::to_string(lineNo) + ": "; };
  while (std::getline(in, line)) {
    ++lineNo;
    // The line without its comment, and whether each string on it is closed.
    std::string code;
    char quote = 0;
    for (char c : line) {
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '#') {
        break;
      }
      code += c;
    }
    if (quote) throw std::runtime_error(where() + "a string has no closing " + quote);
    if (code.find("\"\"\"") != std::string::npos || code.find("\'\'\'") != std::string::npos)
      throw std::runtime_error(where() +
                               "multi-line strings are not read; write the value on one line");
    std::smatch m;
    if (arrayDepth > 0) { // the rest of a [ ... ] list started above
      for (char c : code)
        arrayDepth += c == '[' ? 1 : c == ']' ? -1 : 0;
      continue;
    }
    if (code.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (std::regex_match(code, m, header)) {
      table = m[1].str();
      continue;
    }
    if (!std::regex_match(code, m, keyValue))
      throw std::runtime_error(where() + "expected `key = value`, a `[table]` or a comment, not '" +
                               line + "'");
    const std::string key = table + "." + m[1].str();
    const auto [it, fresh] = seen.emplace(key, lineNo);
    if (!fresh)
      throw std::runtime_error(where() + "'" + m[1].str() + "' is given twice in [" + table +
                               "] (first on line " + std::to_string(it->second) + "); keep one");
    const std::string value = m[2].str();
    if (!value.empty() && value[0] == '[')
      for (char c : value)
        arrayDepth += c == '[' ? 1 : c == ']' ? -1 : 0;
  }
  if (arrayDepth > 0)
    throw std::runtime_error("config '" + file + "': a [ ... ] list has no closing ']'");
}

// The command words (`fem biaxial`): CLI11 reports an unknown one only as "A subcommand is
// required"; name it and the commands there are instead. Options before the words (--config
// FILE, --version) are skipped.
void checkCommandWords(CLI::App& app, const std::vector<std::string>& args) {
  CLI::App* level = &app;
  std::string path = "femxdem";
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& w = args[i];
    if (w == "--config") {
      ++i;
      continue;
    }
    if (w.empty() || w[0] == '-') {
      if (level == &app) continue;
      return; // the command's own options follow
    }
    const auto subs = level->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) return;
    CLI::App* next = nullptr;
    std::string names;
    for (CLI::App* s : subs) {
      names += (names.empty() ? "" : ", ") + s->get_name();
      if (s->get_name() == w) next = s;
    }
    if (!next)
      throw std::runtime_error("'" + w + "' is not a command of " + path +
                               "; the commands are: " + names + " (see " + path + " --help)");
    if (w == "run") return;
    level = next;
    path += " " + w;
  }
}

std::vector<std::string> runArguments(const std::string& file, CLI::App& app) {
  checkConfigFile(file);
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot open config file '" + file + "'");
  const std::regex header(R"(^\s*\[\s*([A-Za-z0-9_-]+)\.([A-Za-z0-9_-]+)\s*\]\s*(#.*)?$)");
  std::vector<std::vector<std::string>> commands;
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    std::smatch m;
    if (!std::regex_match(line, m, header)) continue;
    CLI::App* group = nullptr;
    try {
      group = app.get_subcommand(m[1].str());
      group->get_subcommand(m[2].str());
    } catch (const CLI::OptionNotFound&) {
      throw std::runtime_error("config '" + file + "' line " + std::to_string(lineNo) + ": [" +
                               m[1].str() + "." + m[2].str() +
                               "] is not a femxdem command (see femxdem --help)");
    }
    commands.push_back({m[1].str(), m[2].str()});
  }
  if (commands.size() != 1)
    throw std::runtime_error("config '" + file +
                             "' must hold exactly one command table such as "
                             "[fem.biaxial] or [rev.prepare]; it holds " +
                             std::to_string(commands.size()));
  return {"femxdem", "--config", file, commands[0][0], commands[0][1]};
}

} // namespace

namespace femxdem::apps {

int runCommandLine(std::vector<std::string> args) {
  const auto world = femxdem::coupling::Communicator::world();
  CLI::App app{"femxdem: FEM x DEM of cohesive granular materials (Nguyen, Combe, Caillerie, "
               "Desrues)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", femxdem::apps::buildDescription());
  app.set_config("--config", "", "TOML file with any of the options (sections per subcommand)");
  // A misspelt key in a config file is an error, not a silently ignored setting.
  app.allow_config_extras(CLI::config_extras_mode::error);
  femxdem::apps::addRevCommands(app);
  femxdem::apps::addTangentCommands(app);
  femxdem::apps::addFemCommands(app);
  femxdem::apps::addDemCommands(app);
  femxdem::apps::addBenchCommands(app);
  app.add_subcommand("run", "run the command a TOML file describes: femxdem run FILE.toml")
      ->allow_extras();
  const std::size_t argc = args.size();
  if (argc >= 2 && args[1] == "run") {
    if (argc == 3 && (args[2] == "--help" || args[2] == "-h")) {
      std::printf("femxdem run FILE.toml: run the command whose table the file holds, e.g.\n"
                  "  [fem.biaxial]\n  mesh = \"8x8\"\n  rev = \"rev.h5\"\n  out = \"run\"\n"
                  "(keys: the command's option names without '--', see its --help)\n");
      return 0;
    }
    if (argc != 3) {
      std::fprintf(stderr, "femxdem run: usage: femxdem run FILE.toml\n");
      return kUsageError;
    }
    try {
      args = runArguments(args[2], app);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "femxdem run: error: %s\n", e.what());
      return kUsageError;
    }
  }
  if (world.size() > 1) {
    bool coupled = false; // fem biaxial and fem solve spread their REVs over the ranks
    for (std::size_t i = 1; i + 1 < args.size(); ++i)
      coupled =
          coupled || (args[i] == "fem" && (args[i + 1] == "biaxial" || args[i + 1] == "solve"));
    if (!coupled) {
      if (world.rank() == 0)
        std::fprintf(stderr,
                     "femxdem: error: %d MPI ranks: only `fem biaxial` and `fem solve` run over "
                     "several ranks; run this command without mpirun (or with -np 1)\n",
                     world.size());
      return 1;
    }
  }
  try {
    checkCommandWords(app, args);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "femxdem: error: %s\n", e.what());
    return kUsageError;
  }
  for (std::size_t i = 1; i + 1 < args.size(); ++i)
    if (args[i] == "--config") {
      try {
        checkConfigFile(args[i + 1]);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "femxdem: error: %s\n", e.what());
        return kUsageError;
      }
    }
  std::vector<char*> cargs;
  for (auto& a : args)
    cargs.push_back(a.data());
  try {
    app.parse(static_cast<int>(cargs.size()), cargs.data());
  } catch (const CLI::ConfigError& e) {
    std::fprintf(stderr,
                 "femxdem: error: config file: %s (an unknown or misspelt key; the keys are the "
                 "command's option names without '--', see its --help)\n",
                 e.what());
    return kUsageError;
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code(); // a command's own error, already reported
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" of exit code 0; every other parse error is a usage
    // error (docs/errors.md).
    const int code = app.exit(e);
    return code == 0 ? 0 : kUsageError;
  }
  return 0;
}

} // namespace femxdem::apps
