# Host code shared by the generator (codegen/) and the HIL tools (hil/): the
# error type, the numeric CSV reader, numbers, output, sub-commands, hashes, order statistics
# (common/), and the ProMP trainer with its in-memory tables (promp/). Host
# code may throw (common/error.hpp); the runtime may not.
add_library(prescient_host_common STATIC common/csv.cpp common/sha256.cpp common/output.cpp common/subcommand.cpp common/xml_guard.cpp)
target_include_directories(prescient_host_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(prescient_host_common PRIVATE ${PRESCIENT_WARN_FLAGS})
# SHA-256 of the generator's inputs from libsodium (found in src/link/).
target_include_directories(prescient_host_common PRIVATE ${PRESCIENT_SODIUM_INCLUDE_DIR})
target_link_libraries(prescient_host_common PUBLIC ${PRESCIENT_SODIUM_LIBRARY})

# ProMP training: a library shared by the generator's `promp` subcommand, the
# prescient-hil evaluation and replay, and the tests.
add_library(prescient_promp_training STATIC promp/training.cpp)
target_include_directories(prescient_promp_training PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(prescient_promp_training PUBLIC prescient_host_common prescient::runtime)
target_compile_options(prescient_promp_training PRIVATE ${PRESCIENT_WARN_FLAGS})
