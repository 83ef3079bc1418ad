# The real-kernel target stage (README.md here): strider-drive booted in an emulated machine,
# arm64 for the cross build, amd64 for the host build. Label `target`; run.sh exits 77 (CTest:
# skipped, with the missing piece named) where QEMU, the kernel package or a tool is missing.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64)$")
  set(_strider_target_arch arm64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(_strider_target_arch amd64)
else()
  message(STATUS "target tests: no emulated machine for ${CMAKE_SYSTEM_PROCESSOR}")
  return()
endif()
add_test(NAME target.${_strider_target_arch}
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh --arch ${_strider_target_arch}
          --drive $<TARGET_FILE:strider-drive> --robot $<TARGET_FILE:strider-robot>
          --work ${CMAKE_CURRENT_BINARY_DIR}/${_strider_target_arch})
set_tests_properties(target.${_strider_target_arch} PROPERTIES
  LABELS target SKIP_RETURN_CODE 77 TIMEOUT 480 RUN_SERIAL TRUE)
