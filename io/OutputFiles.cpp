#include "io/OutputFiles.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace femxdem::io {

namespace fs = std::filesystem;

namespace {

fs::path normalised(const std::string& p) {
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::path(p).lexically_normal() : abs;
}

std::string quoted(const NamedPath& n) {
  return n.option + " '" + n.path + "'";
}

// The folder a file at path goes into ("." for a bare name).
fs::path parentOf(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

void checkWritableFolder(const fs::path& dir, const NamedPath& out, const char* what) {
  std::error_code ec;
  if (!fs::exists(dir, ec))
    throw OutputError(quoted(out) + ": the folder '" + dir.string() + "' does not exist; " +
                      "create it first or choose another " + what);
  if (!fs::is_directory(dir, ec))
    throw OutputError(quoted(out) + ": '" + dir.string() + "' is not a folder");
}

// Creates and removes "<path>.part": the one test of writability that also holds for root
// and for read-only or full file systems.
void probeCreate(const NamedPath& out) {
  const std::string part = out.path + ".part";
  std::FILE* f = std::fopen(part.c_str(), "wb");
  if (!f)
    throw OutputError(quoted(out) + ": cannot create a file there (" + std::strerror(errno) +
                      "); choose a writable folder");
  std::fclose(f);
  std::remove(part.c_str());
}

} // namespace

bool samePath(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  return normalised(a) == normalised(b);
}

void checkOutputs(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const NamedPath& o = outputs[k];
    if (o.path.empty() && o.optional) continue;
    if (o.path.empty()) throw OutputError(o.option + " is empty: name the file to write");
    for (const NamedPath& in : inputs)
      if (!in.path.empty() && samePath(in.path, o.path))
        throw OutputError(quoted(o) + " is also the input " + quoted(in) +
                          ": writing it would destroy the input; choose another " + o.option);
    for (std::size_t j = 0; j < k; ++j)
      if (!outputs[j].path.empty() && samePath(outputs[j].path, o.path))
        throw OutputError(quoted(o) + " and " + quoted(outputs[j]) +
                          " are the same file; give each output its own name");
    std::error_code ec;
    if (fs::is_directory(o.path, ec))
      throw OutputError(quoted(o) + " is a folder; " + o.option + " takes a file name");
    checkWritableFolder(parentOf(o.path), o, "file name");
    probeCreate(o);
  }
}

void checkOutputFolder(const NamedPath& folder, const std::vector<NamedPath>& inputs) {
  if (folder.path.empty()) throw OutputError(folder.option + " is empty: name the folder");
  std::error_code ec;
  const fs::path dir(folder.path);
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw OutputError(quoted(folder) + " is a file; " + folder.option + " takes a folder");
  for (const NamedPath& in : inputs) {
    if (in.path.empty()) continue;
    if (samePath(in.path, folder.path))
      throw OutputError(quoted(folder) + " is also the input " + quoted(in) + "; choose another " +
                        folder.option);
  }
  if (fs::is_directory(dir, ec)) {
    const NamedPath probe{folder.option, (dir / ".femxdem-write-test").string()};
    probeCreate(probe);
    return;
  }
  const fs::path parent = parentOf(fs::path(folder.path).lexically_normal().string());
  checkWritableFolder(parent, folder, "folder");
  probeCreate({folder.option, folder.path});
}

TextOutput::TextOutput(std::string path) : path_(std::move(path)), part_(path_ + ".part") {
  out_.open(part_, std::ios::out | std::ios::trunc);
  if (!out_)
    throw OutputError("cannot create '" + part_ + "' for '" + path_ + "' (" + std::strerror(errno) +
                      ")");
}

TextOutput::~TextOutput() {
  if (!committed_) {
    out_.close();
    std::remove(part_.c_str());
  }
}

void TextOutput::check(const char* what) {
  if (!out_)
    throw OutputError(std::string(what) + " '" + path_ + "' failed (" + std::strerror(errno) +
                      ", a full disk?); " +
                      (fs::exists(path_) ? "the earlier file is kept" : "nothing was written"));
}

void TextOutput::flush() {
  out_.flush();
  check("writing");
}

void TextOutput::commit() {
  out_.flush();
  check("writing");
  out_.close();
  check("closing");
  std::error_code ec;
  fs::rename(part_, path_, ec);
  if (ec) throw OutputError("cannot rename '" + part_ + "' to '" + path_ + "': " + ec.message());
  committed_ = true;
}

void writeTextAtomically(const std::string& path, const std::string& text) {
  TextOutput out(path);
  out.stream() << text;
  out.commit();
}

} // namespace femxdem::io
