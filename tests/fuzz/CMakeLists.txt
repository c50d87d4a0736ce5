# SPDX-License-Identifier: BSD-3-Clause
# libFuzzer targets (tools/fuzz.sh runs them; corpus/ holds their committed seeds).
foreach(target fuzz_model fuzz_plugin_name fuzz_view_text fuzz_example)
  add_executable(${target} ${target}.cpp)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_link_libraries(fuzz_model PRIVATE lrp_eval ZLIB::ZLIB)
target_link_libraries(fuzz_plugin_name PRIVATE lrp_io)
target_link_libraries(fuzz_view_text PRIVATE lrp_io)
target_link_libraries(fuzz_example PRIVATE lrp_io)
