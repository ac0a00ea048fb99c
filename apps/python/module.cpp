// The compiled half of the Python module femxdem (docs/python.md): the command line run in
// this process (run_command), REV states with numpy views of their arrays (Rev) and a batch
// of REVs advanced along F paths a script gives (RevBatch). The rest, the commands as
// Python functions, is apps/python/femxdem/__init__.py; both call the library the
// executable uses, through the same checks and messages.
#include "apps/BuildInfo.hpp"
#include "apps/CommandLine.hpp"
#include "apps/DemOptions.hpp"
#include "batch/BiaxialTest.hpp"
#include "batch/RevBatch.hpp"
#include "batch/RevStateFile.hpp"
#include "io/Hdf5File.hpp"
#include "io/OutputFiles.hpp"

#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

namespace py = pybind11;
using namespace femxdem;

namespace {

using Exec = Kokkos::DefaultExecutionSpace;
using Batch = batch::RevBatch<Exec>;

// What a failed command or call raises: femxdem.Error (a RuntimeError), with the message
// the executable prints.
class Error : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// ---- Kokkos, once for the process ------------------------------------------------------

class PyRevBatch;
std::set<PyRevBatch*>& liveBatches() {
  static std::set<PyRevBatch*> batches;
  return batches;
}

void initialize(int threads) {
  if (threads < 0) throw Error("threads must be >= 0 (0: the OpenMP default)");
  if (Kokkos::is_initialized()) {
    if (threads > 0 && threads != Exec::concurrency())
      throw Error("femxdem is already running with " + std::to_string(Exec::concurrency()) +
                  " threads; call femxdem.initialize(threads=" + std::to_string(threads) +
                  ") before anything else in the script");
    return;
  }
  Kokkos::InitArguments args;
  if (threads > 0) args.num_threads = threads;
  args.disable_warnings = true;
  Kokkos::initialize(args);
}
void ensureKokkos() {
  initialize(0);
}
void finalizeAtExit();

// ---- the command line --------------------------------------------------------------------

// A file descriptor sent elsewhere for the life of the object (stdout to /dev/null, stderr
// to a file), back where it was afterwards.
class Redirect {
public:
  Redirect(int fd, int target) : fd_(fd), saved_(::dup(fd)) {
    std::fflush(nullptr);
    if (saved_ < 0 || ::dup2(target, fd) < 0) throw Error("cannot redirect file descriptor");
  }
  ~Redirect() {
    std::fflush(nullptr);
    ::dup2(saved_, fd_);
    ::close(saved_);
  }
  Redirect(const Redirect&) = delete;
  Redirect& operator=(const Redirect&) = delete;

private:
  int fd_, saved_;
};

// The lines of `text` that report an error, without the program's "femxdem...: error: "
// prefix; where none does (CLI11's usage errors), the text without CLI11's --help advice.
std::string errorLines(const std::string& text) {
  std::istringstream in(text);
  std::string line, errors, rest;
  while (std::getline(in, line)) {
    const auto at = line.find("error: ");
    if (at != std::string::npos)
      errors += (errors.empty() ? "" : "\n") + line.substr(at + 7);
    else if (line.rfind("Run with --help", 0) != 0) // CLI11's advice, which means nothing here
      rest += (rest.empty() ? "" : "\n") + line;
  }
  // A usage error of CLI11 is its message alone, without the prefix.
  return errors.empty() ? rest : errors;
}

// `femxdem ARGS...` in this process. Its stderr goes through a pipe: passed on as it comes
// (quiet: not passed on) and kept, so that on failure it becomes the message of
// femxdem.Error. quiet also sends its stdout nowhere.
void runCommand(const std::vector<std::string>& args, bool quiet) {
  ensureKokkos();
  std::vector<std::string> argv{"femxdem"};
  argv.insert(argv.end(), args.begin(), args.end());
  int fds[2];
  if (::pipe(fds) != 0) throw Error("cannot open a pipe for the command's messages");
  const int realStderr = ::dup(2);
  std::string text;
  std::thread reader([&]() {
    char buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) {
      text.append(buf, static_cast<std::size_t>(n));
      if (!quiet && ::write(realStderr, buf, static_cast<std::size_t>(n)) < 0) {
      }
    }
  });
  int code = 0;
  {
    py::gil_scoped_release release;
    std::exception_ptr failure;
    try {
      Redirect toPipe(2, fds[1]);
      const int devnull = quiet ? ::open("/dev/null", O_WRONLY) : -1;
      {
        std::unique_ptr<Redirect> silence;
        if (devnull >= 0) silence = std::make_unique<Redirect>(1, devnull);
        code = apps::runCommandLine(argv);
      }
      if (devnull >= 0) ::close(devnull);
    } catch (...) {
      failure = std::current_exception();
    }
    ::close(fds[1]); // the reader sees the end of the pipe
    reader.join();
    ::close(fds[0]);
    ::close(realStderr);
    if (failure) std::rethrow_exception(failure);
  }
  if (code != 0) {
    std::string msg = errorLines(text);
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' '))
      msg.pop_back();
    if (msg.empty()) msg = "exit code " + std::to_string(code);
    throw Error(msg);
  }
}

// ---- REV states ----------------------------------------------------------------------------

// A REV state held by Python; its arrays are read-only numpy views on it. A view keeps the
// state it shows alive: Rev.deform gives the Rev a new state, and views taken before show
// the old one, never freed memory.
struct PyRev {
  std::shared_ptr<const batch::RevState> state;
  explicit PyRev(batch::RevState s)
      : state(std::make_shared<const batch::RevState>(std::move(s))) {}
  const batch::RevState& get() const { return *state; }
};

py::capsule keepAlive(const PyRev& r) {
  return py::capsule(new std::shared_ptr<const batch::RevState>(r.state), [](void* p) {
    delete static_cast<std::shared_ptr<const batch::RevState>*>(p);
  });
}

template <class T> py::array view(const std::vector<T>& v, py::handle owner) {
  py::array a(py::dtype::of<T>(), {static_cast<py::ssize_t>(v.size())}, {sizeof(T)}, v.data(),
              owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}
py::array view2x2(const std::array<double, 4>& m, py::handle owner) {
  py::array a(py::dtype::of<double>(), {2, 2}, {2 * sizeof(double), sizeof(double)}, m.data(),
              owner);
  a.attr("setflags")(py::arg("write") = false);
  return a;
}
py::dict paramsDict(const batch::RevParams& p) {
  py::dict d;
  d["sigma0"] = p.sigma0;
  d["kappa"] = p.kappa;
  d["kn_over_kt"] = p.knOverKt;
  d["mu"] = p.mu;
  d["pstar"] = p.pstar;
  d["radius_ratio"] = p.radiusRatio;
  d["density"] = p.density;
  d["mean_diameter"] = p.meanDiameter;
  return d;
}

py::dict summaryDict(const batch::RevSummary& s) {
  py::dict d;
  d["particles"] = s.particles;
  d["contacts"] = s.contacts;
  d["cohesive_contacts"] = s.cohesiveContacts;
  d["tensile_contacts"] = s.tensileContacts;
  d["rattlers"] = s.rattlers;
  d["coordination"] = s.coordination;
  d["packing_fraction"] = s.packingFraction;
  d["mean_fn"] = s.meanFn;
  d["min_fn"] = s.minFn;
  d["max_fn"] = s.maxFn;
  return d;
}

// ---- a batch of REVs -------------------------------------------------------------------

// Every REV of a macro code's mesh in one batch: increments of F imposed on all, one
// advance, stresses back; commit/restore for Newton iterations (batch/RevBatch.hpp).
class PyRevBatch {
public:
  PyRevBatch(const std::vector<const PyRev*>& revs, const std::vector<std::string>& options) {
    if (revs.empty()) throw py::value_error("RevBatch: give at least one Rev");
    // The DEM options as `rev deform` takes them: the same names, defaults and checks.
    CLI::App app{"RevBatch"};
    apps::addDemOptions(&app, dem_);
    std::vector<std::string> argv(options.rbegin(), options.rend()); // CLI11 parses from the back
    try {
      app.parse(argv);
    } catch (const CLI::ParseError& e) {
      throw Error(std::string("RevBatch: ") + e.what());
    }
    apps::checkLoadingRate(dem_.controls);
    const auto& p0 = revs[0]->get().params;
    Batch::Config cfg;
    cfg.numRevs = static_cast<int>(revs.size());
    cfg.maxParticles = 0;
    for (std::size_t k = 0; k < revs.size(); ++k) {
      const auto& p = revs[k]->get().params;
      if (p.sigma0 != p0.sigma0 || p.kappa != p0.kappa || p.knOverKt != p0.knOverKt ||
          p.mu != p0.mu || p.pstar != p0.pstar || p.density != p0.density ||
          p.meanDiameter != p0.meanDiameter)
        throw Error("RevBatch: Rev " + std::to_string(k) +
                    " has other contact parameters than Rev 0; one batch has one parameter "
                    "set (make the REVs with the same Rev.prepare options)");
      cfg.maxParticles = std::max(cfg.maxParticles, revs[k]->get().numParticles());
    }
    cfg.params = p0;
    cfg.controls = dem_.controls;
    ensureKokkos();
    batch_ = std::make_unique<Batch>(cfg);
    for (std::size_t k = 0; k < revs.size(); ++k)
      batch_->load(static_cast<int>(k), revs[k]->get());
    for (std::size_t k = 0; k < revs.size(); ++k)
      seeds_.push_back(revs[k]->get().seed), prepared_.push_back(revs[k]->get().prepared);
    liveBatches().insert(this);
  }
  ~PyRevBatch() {
    liveBatches().erase(this);
    release();
  }
  void release() { batch_.reset(); }

  int size() const { return static_cast<int>(seeds_.size()); }

  // h: (n, 2, 2) increments of F, one per REV, or one (2, 2) for all.
  py::dict deform(const py::array_t<double, py::array::c_style | py::array::forcecast>& h) {
    Batch& b = get();
    const int n = size();
    if (!(h.size() == 4 || h.size() == 4 * static_cast<py::ssize_t>(n)))
      throw py::value_error("RevBatch.deform: h is one 2 x 2 increment or one per REV, shape (" +
                            std::to_string(n) + ", 2, 2)");
    const double* p = h.data();
    const auto F = b.deformationGradients();
    std::vector<std::array<double, 4>> dF(n);
    for (int k = 0; k < n; ++k) {
      const double* q = h.size() == 4 ? p : p + 4 * k;
      dF[k] = {q[0], q[1], q[2], q[3]};
      std::vector<double> g(q, q + 4);
      for (double v : g)
        apps::checkFinite("h", v);
      apps::checkIncrement(F[k], g, b.strainRate() * b.timeStep(k), dem_.maxSteps,
                           dem_.controls.inertialNumber);
    }
    batch::AdvanceReport rep;
    {
      py::gil_scoped_release release;
      b.imposeIncrement(dF);
      rep = b.advance(dem_.maxSteps);
    }
    if (rep.notConverged)
      throw Error("RevBatch.deform: " + std::to_string(rep.notConverged) +
                  " REV(s) did not reach equilibrium within max_steps " +
                  std::to_string(dem_.maxSteps) +
                  "; restore() goes back to the last commit (then smaller increments or a "
                  "larger max_steps)");
    py::dict d;
    d["rev_steps"] = rep.revSteps;
    d["max_steps_one_rev"] = rep.maxStepsOneRev;
    d["particle_steps"] = rep.particleSteps;
    d["seconds"] = rep.seconds;
    return d;
  }
  void commit() { get().commit(); }
  void restore() { get().restore(); }
  py::array stress() const { return stack(get().stresses()); }
  py::array F() const { return stack(get().deformationGradients()); }
  PyRev rev(int k) const {
    if (k < 0) k += size();
    if (k < 0 || k >= size())
      throw py::index_error("RevBatch.rev: index " + std::to_string(k) + " of " +
                            std::to_string(size()) + " REVs");
    auto s = get().extract(k);
    s.seed = seeds_[k];
    s.prepared = prepared_[k];
    return PyRev(std::move(s));
  }

private:
  Batch& get() const {
    if (!batch_) throw Error("RevBatch: released (the interpreter is exiting)");
    return *batch_;
  }
  static py::array stack(const std::vector<std::array<double, 4>>& m) {
    py::array_t<double> a({static_cast<py::ssize_t>(m.size()), py::ssize_t(2), py::ssize_t(2)});
    double* p = a.mutable_data();
    for (std::size_t k = 0; k < m.size(); ++k)
      for (int c = 0; c < 4; ++c)
        p[4 * k + c] = m[k][c];
    return a;
  }
  apps::DemOptions dem_;
  std::unique_ptr<Batch> batch_;
  std::vector<std::uint64_t> seeds_;
  std::vector<bool> prepared_;
};

void finalizeAtExit() {
  for (PyRevBatch* b : liveBatches())
    b->release(); // device Views must go before Kokkos does
  if (Kokkos::is_initialized()) Kokkos::finalize();
}

} // namespace

PYBIND11_MODULE(_femxdem, m) {
  m.doc() = "femxdem's compiled core (use the package femxdem)";
  static py::exception<Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      error(e.what());
    } catch (const io::Hdf5Error& e) {
      error(e.what());
    } catch (const batch::RevBatchError& e) {
      error(e.what());
    } catch (const io::OutputError& e) {
      error(e.what());
    }
  });
  py::module_::import("atexit").attr("register")(py::cpp_function(&finalizeAtExit));

  m.def("initialize", &initialize, py::arg("threads") = 0,
        "Start the engine with this many OpenMP threads (0: OMP_NUM_THREADS or every core). "
        "Optional; the first call that needs it starts it with the default.");
  m.def(
      "threads",
      []() {
        ensureKokkos();
        return Exec::concurrency();
      },
      "The number of threads the engine runs with.");
  m.def("build_description", &apps::buildDescription, "What `femxdem --version` prints.");
  m.def(
      "mohr_coulomb_fit",
      [](double s1a, double s3a, double s1b, double s3b) -> py::object {
        const auto mc = batch::mohrCoulombFit(s1a, s3a, s1b, s3b);
        if (!mc.valid) return py::none();
        return py::make_tuple(mc.phiDegrees, mc.cohesion);
      },
      py::arg("s1a"), py::arg("s3a"), py::arg("s1b"), py::arg("s3b"),
      "(phi in degrees, C) of the Mohr-Coulomb line tangent to two circles given by their "
      "principal stresses (compression positive), as `dem mohr-coulomb` fits it; None where "
      "no such line exists.");
  m.def("run_command", &runCommand, py::arg("args"), py::arg("quiet") = false,
        "Run `femxdem ARGS...` in this process; raises femxdem.Error with its message.");

  py::class_<PyRev>(m, "Rev", "A REV state: discs, contacts, cell and stress (read-only views).")
      .def_static(
          "load", [](const std::string& path) { return PyRev(batch::readRevState(path)); },
          py::arg("path"), "Read a REV file (what `rev prepare` writes).")
      .def(
          "save",
          [](const PyRev& r, const std::string& path) {
            io::checkOutputs({}, {{"path", path}});
            batch::writeRevState(path, r.get());
          },
          py::arg("path"), "Write the REV file, complete or not at all.")
      .def("copy", [](const PyRev& r) { return PyRev(r.get()); })
      .def(
          "_assign", [](PyRev& r, const PyRev& other) { r.state = other.state; },
          "Take other's state (views taken before keep showing the old one).")
      .def_property_readonly("particles", [](const PyRev& r) { return r.get().numParticles(); })
      .def_property_readonly("seed", [](const PyRev& r) { return r.get().seed; })
      .def_property_readonly("prepared", [](const PyRev& r) { return r.get().prepared; })
      .def_property_readonly(
          "params", [](const PyRev& r) { return paramsDict(r.get().params); },
          "Table 1's parameters (a dict)")
      .def_property_readonly("radii", [](const PyRev& r) { return view(r.get().r, keepAlive(r)); })
      .def_property_readonly("x", [](const PyRev& r) { return view(r.get().x, keepAlive(r)); })
      .def_property_readonly("y", [](const PyRev& r) { return view(r.get().y, keepAlive(r)); })
      .def_property_readonly(
          "positions",
          [](const PyRev& r) {
            const auto& s = r.get();
            const int n = s.numParticles();
            py::array_t<double> a({static_cast<py::ssize_t>(n), py::ssize_t(2)});
            double* p = a.mutable_data();
            for (int i = 0; i < n; ++i)
              p[2 * i] = s.x[i], p[2 * i + 1] = s.y[i];
            return a;
          },
          "(n, 2) disc centres inside the cell (a copy: x and y are stored apart)")
      .def_property_readonly(
          "stress", [](const PyRev& r) { return view2x2(r.get().stress, keepAlive(r)); },
          "Love-Weber stress, compression positive, [[xx, xy], [yx, yy]]")
      .def_property_readonly(
          "F", [](const PyRev& r) { return view2x2(r.get().F, keepAlive(r)); },
          "deformation gradient since preparation")
      .def_property_readonly(
          "H", [](const PyRev& r) { return view2x2(r.get().H, keepAlive(r)); },
          "cell, H = F H0, its vectors the columns")
      .def_property_readonly(
          "contacts",
          [](const PyRev& r) {
            const auto& s = r.get();
            py::dict d;
            d["i"] = view(s.ci, keepAlive(r));
            d["j"] = view(s.cj, keepAlive(r));
            d["fn"] = view(s.fn, keepAlive(r));
            d["ft"] = view(s.ft, keepAlive(r));
            d["cohesive"] = view(s.cohesive, keepAlive(r));
            return d;
          },
          "contacts i < j: normal force fn (f_el + f_c, compression positive), tangential "
          "ft, cohesive flag")
      .def("summary", [](const PyRev& r) { return summaryDict(batch::summarize(r.get())); })
      .def("__repr__", [](const PyRev& r) {
        const auto& s = r.get();
        std::ostringstream o;
        o << "<femxdem.Rev " << s.numParticles() << " discs, " << s.ci.size()
          << " contacts, stress/sigma0 [" << s.stress[0] / s.params.sigma0 << " "
          << s.stress[3] / s.params.sigma0 << "]>";
        return o.str();
      });

  py::class_<PyRevBatch>(m, "RevBatch",
                         "REVs advanced together along increments of F (a macro code's "
                         "Gauss points).")
      .def(py::init<const std::vector<const PyRev*>&, const std::vector<std::string>&>(),
           py::arg("revs"), py::arg("options") = std::vector<std::string>{})
      .def("__len__", &PyRevBatch::size)
      .def("deform", &PyRevBatch::deform, py::arg("h"),
           "Impose the increments h of F (one (2, 2), or (n, 2, 2)) and advance every REV to "
           "equilibrium.")
      .def("commit", &PyRevBatch::commit, "Keep the current states (restore() goes back here).")
      .def("restore", &PyRevBatch::restore, "Go back to the states at the last commit.")
      .def_property_readonly("stress", &PyRevBatch::stress,
                             "(n, 2, 2) Love-Weber stresses, compression positive")
      .def_property_readonly("F", &PyRevBatch::F, "(n, 2, 2) deformation gradients")
      .def("rev", &PyRevBatch::rev, py::arg("k"), "REV k's current state as a Rev");
}
