# The layering check (toolchain/check_layering.py: the include graph against docs/architecture.md's
# "Dependencies" table) over this tree, and its own test on temporary trees with deliberately wrong includes.
# Both take well under a second and run in every preset.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME toolchain.layering COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/check_layering.py
                                         --root ${CMAKE_SOURCE_DIR})
add_test(NAME toolchain.layering_rejects
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_layering_test.py)
set_tests_properties(toolchain.layering toolchain.layering_rejects PROPERTIES TIMEOUT 60)

# The board-size check's limits (toolchain/check_board_size.py: flash <= 90 % of 256 KB) and the -Os/-O2 weak
# symbol check (toolchain/check_size_optimized.py), each on inputs made by its test: section tables through a
# stand-in size tool, and two objects compiled by the host compiler. Both well under a second.
add_test(NAME toolchain.board_size_limits
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_board_size_test.py)
add_test(NAME toolchain.size_optimized_rejects_shared_templates
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_size_optimized_test.py)
set_tests_properties(toolchain.board_size_limits toolchain.size_optimized_rejects_shared_templates
                     PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77)
# The array filter on the real MIMU4444BT experiments (../shared/data/array/mimu4444; skipped without them):
# accelerometers calibrated per chip from the still poses, decoded by `tnav decode --filter` without the gyros,
# against the mean of the eight gyros: sign right in >= 95 % of the samples above 500 deg/s, omega vector RMS
# <= 480 deg/s. Each experiment is decoded with the noise parameters chosen on the other one
# (docs/accel_array.md "The array filter on the MIMU4444 board"). About 10 s each.
foreach(exp_params "1;0.1;300" "2;0.2;1000")
  list(GET exp_params 0 exp)
  list(GET exp_params 1 noise)
  list(GET exp_params 2 walk)
  add_test(NAME toolchain.mimu4444_filter_exp_${exp}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/mimu4444_decode.py --tnav $<TARGET_FILE:tnav>
                   --data ${CMAKE_SOURCE_DIR}/../shared/data/array/mimu4444
                   --work ${CMAKE_CURRENT_BINARY_DIR}/mimu4444_exp_${exp} --experiments ${exp}
                   --accel-noise ${noise} --alpha-walk ${walk} --iterations 4 --check)
  set_tests_properties(toolchain.mimu4444_filter_exp_${exp} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 COST 10)
endforeach()
# The format check (toolchain/check_format.py: every C++ file of the tree against .clang-format, Debian's
# clang-format 14) over this tree, and its own test on temporary trees with a deliberately unformatted file.
# A few seconds; skipped (77) where clang-format is missing.
add_test(NAME toolchain.format COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/check_format.py
                                       --root ${CMAKE_SOURCE_DIR})
add_test(NAME toolchain.format_rejects_unformatted
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_format_test.py)
set_tests_properties(toolchain.format toolchain.format_rejects_unformatted PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
