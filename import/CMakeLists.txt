# ffrig_import: recordings of another tool (a lab's own real-time target) as the rig's task data:
# CSV (libcsv) and MATLAB .mat v5 / v7.3 (libmatio, with HDF5) readers, the checks that make
# the data fit for the tuner, a task file writer that seals events like the logger's, and the
# export of a logged task back to CSV / .mat, and of a tuned theta (JSON, C header, .mat). ffrig-import is the program over it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)  # global: the tests write .mat files too
find_path(CSV_INCLUDE_DIR csv.h)
find_library(CSV_LIBRARY csv)
if(NOT CSV_INCLUDE_DIR OR NOT CSV_LIBRARY)
  message(FATAL_ERROR "libcsv not found (Debian: libcsv-dev)")
endif()

add_library(ffrig_import
  src/csv_recording.cpp
  src/export.cpp
  src/mat_recording.cpp
  src/recording.cpp
  src/recording_check.cpp
  src/task_file_writer.cpp
  src/theta_export.cpp
)
target_include_directories(ffrig_import PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           PRIVATE ${CSV_INCLUDE_DIR})
target_link_libraries(ffrig_import PUBLIC ffrig_rig PRIVATE PkgConfig::MATIO ${CSV_LIBRARY}
                      ffrig_warnings)

add_executable(ffrig-import ffrig_import.cpp)
target_link_libraries(ffrig-import PRIVATE ffrig_import CLI11::CLI11 ffrig_warnings)
# ffrig-export: a tuned theta for a controller of one's own (JSON, C header, .mat; theta_export.hpp).
# ffrig_mcap: a session as MCAP (session_mcap.hpp), written by the MCAP writer of its own
# (mcap_writer.hpp), zstd-compressed (Debian: libzstd-dev); ffrig-export --mcap.
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)  # the format's CRC-32
add_library(ffrig_mcap src/mcap_writer.cpp src/session_mcap.cpp)
target_include_directories(ffrig_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ffrig_mcap PUBLIC ffrig_rig PRIVATE ffrig_session_report PkgConfig::ZSTD
                      ZLIB::ZLIB ffrig_warnings)
add_executable(ffrig-export ffrig_export.cpp)
target_link_libraries(ffrig-export PRIVATE ffrig_import ffrig_mcap ffrig_records CLI11::CLI11
                                           ffrig_warnings)
