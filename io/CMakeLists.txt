# io/: checked HDF5 access and outputs written whole, shared by batch/ and fem/ (no physics here).
add_library(femxdem_io Hdf5File.cpp OutputFiles.cpp)
add_library(femxdem::io ALIAS femxdem_io)
target_include_directories(femxdem_io PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_include_directories(femxdem_io SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(femxdem_io PRIVATE ${HDF5_C_LIBRARIES} femxdem_warnings)
