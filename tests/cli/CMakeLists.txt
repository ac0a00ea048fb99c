# Command-line behaviour: bad input gives a clear error and writes nothing.
set(fail ${CMAKE_CURRENT_SOURCE_DIR}/expect_failure.sh)
set(exe $<TARGET_FILE:femxdem>)
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(tmp ${CMAKE_CURRENT_BINARY_DIR})
function(femxdem_cli_failure name regex)
  add_test(NAME "cli: ${name}" COMMAND ${fail} "${regex}" ${exe} ${ARGN})
  set_tests_properties("cli: ${name}" PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
endfunction()
femxdem_cli_failure("too few particles" "at least 16"
  rev prepare --particles 5 --out ${tmp}/few.h5)
femxdem_cli_failure("NaN option" "must be a finite number"
  rev prepare --particles 20 --mu nan --out ${tmp}/nan.h5)
femxdem_cli_failure("time step over the stability limit" "stability limit"
  rev prepare --particles 20 --dt-factor 0.9 --out ${tmp}/dt.h5)
femxdem_cli_failure("negative radius in CSV" "disc 2 .*radii must be positive"
  rev prepare --from-csv ${data}/negative_radius.csv --cell 10,10 --out ${tmp}/neg.h5)
femxdem_cli_failure("overlapping discs in CSV" "discs 0 and 1 overlap"
  rev prepare --from-csv ${data}/overlapping.csv --cell 10,10 --out ${tmp}/ovl.h5)
femxdem_cli_failure("CSV without cell" "--cell"
  rev prepare --from-csv ${data}/overlapping.csv --out ${tmp}/nocell.h5)
femxdem_cli_failure("missing REV file" "does not exist"
  rev deform --rev ${tmp}/no_such.h5 --grad 0,0,0,-1e-4 --out ${tmp}/x.h5)
femxdem_cli_failure("not an HDF5 file" "not an HDF5 file"
  rev deform --rev ${data}/overlapping.csv --grad 0,0,0,-1e-4 --out ${tmp}/x.h5)
femxdem_cli_failure("grad with three numbers" "four numbers"
  rev deform --rev ${tmp}/no_such.h5 --grad 0,0,-1e-4 --out ${tmp}/x.h5)

# A good CSV packing is prepared, read back by `rev info`, and deformed: the chain of
# commands a user runs, with output checked by regex.
add_test(NAME "cli: prepare from CSV, info, deform"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/csv_chain.sh ${exe} ${data}/square_lattice.csv ${tmp})
set_tests_properties("cli: prepare from CSV, info, deform" PROPERTIES ENVIRONMENT
                     "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# Options from a TOML config file (docs/design.md, "Options, files and messages": every option also settable there).
add_test(NAME "cli: options from a TOML config file"
         COMMAND femxdem --config ${data}/prepare.toml rev prepare --threads 1)
set_tests_properties("cli: options from a TOML config file" PROPERTIES
                     PASS_REGULAR_EXPRESSION "30 discs.*mu 0.40.*wrote from_toml.h5"
                     ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# `rev tangent`: the three methods print the matrix (issue 5).
add_test(NAME "cli: rev tangent, three methods"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tangent_chain.sh ${exe} ${data}/square_lattice.csv ${tmp})
set_tests_properties("cli: rev tangent, three methods" PROPERTIES ENVIRONMENT
                     "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
femxdem_cli_failure("tangent with an unknown method" "method"
  rev tangent --rev ${tmp}/no_such.h5 --method secant)

# `femxdem run FILE.toml`: the file's table names the command.
add_test(NAME "cli: femxdem run a TOML file" COMMAND femxdem run ${data}/prepare.toml)
set_tests_properties("cli: femxdem run a TOML file" PROPERTIES
                     PASS_REGULAR_EXPRESSION "30 discs.*mu 0.40.*wrote from_toml.h5"
                     ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
femxdem_cli_failure("run: config with two commands" "exactly one command table"
  run ${data}/two_commands.toml)

# dem biaxial / dem mohr-coulomb (issue 3).
femxdem_cli_failure("biaxial: unknown mode" "--mode must be compression or extension"
  dem biaxial --rev ${tmp}/no_such.h5 --mode shear --csv ${tmp}/x.csv --out ${tmp}/x.h5)
femxdem_cli_failure("biaxial: strain out of range" "--strain must be in \\(0, 0.9\\)"
  dem biaxial --rev ${tmp}/no_such.h5 --strain 1.5 --csv ${tmp}/x.csv --out ${tmp}/x.h5)
femxdem_cli_failure("biaxial: NaN strain" "--strain must be a finite number"
  dem biaxial --rev ${tmp}/no_such.h5 --strain nan --csv ${tmp}/x.csv --out ${tmp}/x.h5)
femxdem_cli_failure("biaxial: missing REV file" "does not exist"
  dem biaxial --rev ${tmp}/no_such.h5 --csv ${tmp}/x.csv --out ${tmp}/x.h5)
femxdem_cli_failure("mohr-coulomb: missing curve" "cannot open curve file"
  dem mohr-coulomb --compression ${tmp}/no_such.csv --extension ${data}/short_curve.csv)
femxdem_cli_failure("mohr-coulomb: not a biaxial curve" "no column 'eps1'"
  dem mohr-coulomb --compression ${data}/overlapping.csv --extension ${data}/short_curve.csv)
femxdem_cli_failure("mohr-coulomb: no large-strain plateau" "does not reach"
  dem mohr-coulomb --compression ${data}/short_curve.csv --extension ${data}/short_curve.csv)
add_test(NAME "cli: dem biaxial chain, beyond capacity, mohr-coulomb refusal"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dem_chain.sh ${exe} ${tmp})
set_tests_properties("cli: dem biaxial chain, beyond capacity, mohr-coulomb refusal"
                     PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# FEM x DEM --resume (issue 6, Reliability): kill -9 at chosen points, resume, same result.
# results.h5 is compared dataset by dataset with h5py when some Python has it (the first
# Python found, else the system's); without one only curve.csv is compared, and it says so.
find_package(Python3 COMPONENTS Interpreter QUIET)
set(resume_python "")
foreach(candidate ${Python3_EXECUTABLE} /usr/bin/python3)
  if(resume_python STREQUAL "" AND EXISTS ${candidate})
    execute_process(COMMAND ${candidate} -c "import h5py, numpy" RESULT_VARIABLE h5py_missing
                    OUTPUT_QUIET ERROR_QUIET)
    if(NOT h5py_missing)
      set(resume_python ${candidate})
    endif()
  endif()
endforeach()
add_test(NAME "cli: fem biaxial killed and resumed gives the uninterrupted result"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fem_resume.sh ${exe} ${tmp} ${resume_python})
set_tests_properties("cli: fem biaxial killed and resumed gives the uninterrupted result"
                     PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
# The figure scripts name /usr/bin/python3 (Debian's matplotlib and h5py, installed by
# cmake/bootstrap.sh); the test runs where that Python has them.
execute_process(COMMAND /usr/bin/python3 -c "import h5py, numpy, matplotlib"
                RESULT_VARIABLE figures_python_missing OUTPUT_QUIET ERROR_QUIET)
if(NOT figures_python_missing)
  add_test(NAME "cli: figure scripts of a coupled run (Fig. 7, 8, 10-13)"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fem_figures.sh ${exe} ${tmp} /usr/bin/python3
                   ${PROJECT_SOURCE_DIR}/scripts)
  set_tests_properties("cli: figure scripts of a coupled run (Fig. 7, 8, 10-13)"
                       PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
endif()
add_test(NAME "cli: fem biaxial --rev-seeds gives the Gauss points their own REVs"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fem_rev_seeds.sh ${exe} ${tmp})
set_tests_properties("cli: fem biaxial --rev-seeds gives the Gauss points their own REVs"
                     PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
femxdem_cli_failure("fem biaxial: negative REV seed" "--rev-seeds: seeds must be >= 0"
  fem biaxial --mesh 1x2 --rev ${tmp}/none.h5 --rev-seeds 3,-1 --out ${tmp}/seedneg)
femxdem_cli_failure("run: misspelt key in a config file" "config file: .*fem.biaxial.strian.*unknown or misspelt"
  run ${data}/misspelt.toml)

# fem biaxial over MPI ranks (issue 8): 2 ranks give the 1-rank result bit for bit; a rank
# that dies stops the job with a resumable checkpoint. Needs h5py for results.h5 (the
# Python of the resume test); without one, or without MPI, the tests are not registered.
if(FEMXDEM_ENABLE_MPI AND NOT resume_python STREQUAL "")
  foreach(part equal kill)
    add_test(NAME "cli: fem biaxial on 2 MPI ranks (${part})"
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fem_mpi.sh ${exe} ${MPIEXEC_EXECUTABLE} ${tmp}
                     ${resume_python} ${part})
    set_tests_properties("cli: fem biaxial on 2 MPI ranks (${part})" PROPERTIES TIMEOUT 240
                         ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")
  endforeach()
elseif(FEMXDEM_ENABLE_MPI)
  message(WARNING "no Python with h5py: the MPI command-line tests are not registered")
endif()

# A coupled run with the defaults passes its peak (issue: through the peak with defaults).
add_test(NAME "cli: fem biaxial with the defaults passes the peak"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fem_defaults.sh ${exe} ${tmp})
set_tests_properties("cli: fem biaxial with the defaults passes the peak"
                     PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# Bad inputs of every command, one per line of bad_inputs/cases.txt: each is refused with its
# exit code and a message naming the option or file at fault, and leaves every file as it was
# (the fixtures are made by the script: a small REV, damaged copies, CSV, TOML, gmsh files,
# checkpoints of short runs).
add_test(NAME "cli: bad inputs (table)"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.sh $<TARGET_FILE:femxdem>
                 ${CMAKE_CURRENT_BINARY_DIR}/bad_inputs ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs/cases.txt)
set_tests_properties("cli: bad inputs (table)" PROPERTIES ENVIRONMENT
                     "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# Outputs onto a file system that fills up: exit 1, the earlier files kept, no crash at exit,
# no .part left (a small tmpfs; skipped where the test cannot mount one, i.e. not as root).
add_test(NAME "cli: outputs onto a full disk"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/disk_full.sh $<TARGET_FILE:femxdem>
                 ${CMAKE_CURRENT_BINARY_DIR}/disk_full)
set_tests_properties("cli: outputs onto a full disk" PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT
                     "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# `fem solve PROBLEM.toml` (issue 33, docs/problems.md): the biaxial example against fem
# biaxial bit for bit, kill and resume, every example on a coarse variant, the elastic
# strip load against Flamant, bad problem files.
add_test(NAME "cli: fem solve, examples and bad problem files"
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fem_solve.sh ${exe} ${PROJECT_SOURCE_DIR}/examples
                 ${tmp} ${resume_python})
set_tests_properties("cli: fem solve, examples and bad problem files"
                     PROPERTIES ENVIRONMENT "OMP_PROC_BIND=false;OMP_WAIT_POLICY=passive")

# --version names the build: version, git commit and configuration.
add_test(NAME "cli: --version names the commit and the build" COMMAND femxdem --version)
set_tests_properties("cli: --version names the commit and the build" PROPERTIES
                     PASS_REGULAR_EXPRESSION "^femxdem [0-9]+\\.[0-9]+\\.[0-9]+ \\(commit [^;]+; Kokkos [^)]*\\(.*(SERIAL|OPENMP|CUDA).*\\), MPI (ON|OFF), UMFPACK (ON|OFF)")

# Inside a step, Newton's progress (--progress-every 0: after every iteration).
add_test(NAME "cli: fem biaxial --progress-every prints inside a step"
         COMMAND femxdem fem biaxial --mesh 1x2 --material neo-hookean --E 1000 --nu 0.3
                 --strain 0.01 --steps 2 --progress-every 0 --out ${tmp}/progress --overwrite)
set_tests_properties("cli: fem biaxial --progress-every prints inside a step" PROPERTIES
                     PASS_REGULAR_EXPRESSION "\\.\\.\\. next step, attempt 1, iteration 1: residual [0-9.e+-]+, [0-9]+ s into the step")
