#pragma once
// Outputs that cannot cost the user data (docs/errors.md): every file a command writes is
// checked before any work (its folder exists and takes a file, it is none of the command's
// inputs and no other output), is written to "<path>.part" and becomes <path> only when it
// is complete. A write that fails (a full disk) throws naming the file and leaves the
// earlier <path>, if any, as it was.
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace femxdem::io {

class OutputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A file named on the command line, with the option that named it ("--csv"). An empty
// path is an option not given: refused for an output unless it is optional.
struct NamedPath {
  std::string option;
  std::string path;
  bool optional = false;
};

// True when a and b name the same file: the same inode where both exist, else the same
// absolute, normalised path (a file an output would create).
bool samePath(const std::string& a, const std::string& b);

// Refuses, before any work, an output that is also an input or another output, an output
// that is a folder, and an output whose folder does not exist or does not take a new file
// (tried by creating and removing "<path>.part"). Empty inputs and optional outputs are
// skipped; an empty output that is not optional is refused.
void checkOutputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

// Like checkOutputs for a folder of results (`fem biaxial --out DIR`): DIR may exist as a
// folder or be created in an existing, writable parent; it must not be a file, nor hold
// or be any input.
void checkOutputFolder(const NamedPath& folder, const std::vector<NamedPath>& inputs);

// A text file written to "<path>.part"; commit() checks every write, closes and renames it
// to <path>. Destroyed uncommitted (an exception, a rejected run), the .part is removed.
class TextOutput {
public:
  explicit TextOutput(std::string path);
  TextOutput(const TextOutput&) = delete;
  TextOutput& operator=(const TextOutput&) = delete;
  ~TextOutput();

  std::ostream& stream() { return out_; }
  const std::string& path() const { return path_; }
  // Flushes what is written so far to "<path>.part" (a curve a kill must not lose entirely);
  // throws if a write failed.
  void flush();
  void commit();

private:
  void check(const char* what);
  std::string path_, part_;
  std::ofstream out_;
  bool committed_ = false;
};

// Writes text to path through a TextOutput: complete or not at all.
void writeTextAtomically(const std::string& path, const std::string& text);

} // namespace femxdem::io
