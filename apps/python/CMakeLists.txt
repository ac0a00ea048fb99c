# The Python module femxdem: a package folder in the build tree, python/femxdem/, holding
# __init__.py and the compiled _femxdem (PYTHONPATH=BUILD/python, docs/python.md).
# NO_EXTRAS: no link-time optimisation of the module, which only forwards to the libraries
# (with it, linking the module took minutes on two cores).
pybind11_add_module(_femxdem NO_EXTRAS module.cpp)
target_link_libraries(_femxdem PRIVATE femxdem_cli femxdem_warnings)
set(femxdem_python_dir ${PROJECT_BINARY_DIR}/python/femxdem)
set_target_properties(_femxdem PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${femxdem_python_dir})
# Copied again whenever it changes (configure_file makes CMake watch it).
configure_file(femxdem/__init__.py ${femxdem_python_dir}/__init__.py COPYONLY)
