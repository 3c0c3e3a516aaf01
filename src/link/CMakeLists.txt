# libsodium (Debian libsodium-dev; libsodium-dev:arm64 in the cross sysroot)
# for the link's MAC: crypto_auth (HMAC-SHA-512-256). Found by path so the
# cross build's find roots (toolchain/aarch64-linux-gnu.cmake) apply.
find_path(PRESCIENT_SODIUM_INCLUDE_DIR sodium.h REQUIRED)
find_library(PRESCIENT_SODIUM_LIBRARY NAMES sodium REQUIRED)
target_sources(prescient_runtime PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/packet.cpp ${CMAKE_CURRENT_SOURCE_DIR}/receiver.cpp ${CMAKE_CURRENT_SOURCE_DIR}/feedback.cpp)
target_include_directories(prescient_runtime PRIVATE ${PRESCIENT_SODIUM_INCLUDE_DIR})
target_link_libraries(prescient_runtime PUBLIC ${PRESCIENT_SODIUM_LIBRARY})
