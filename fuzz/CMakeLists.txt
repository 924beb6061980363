# Fuzz targets, one LLVMFuzzerTestOneInput per reader of untrusted bytes.
# With ARISO_FUZZ (the `fuzz` preset: clang, ASan + UBSan) they link
# libFuzzer for long runs; otherwise each is a program that replays its seed
# corpus (corpus/NAME/, made by make_corpus.sh) and mutations of it for a
# few seconds, run by the tests in the release and the sanitizer builds.
# Each links the layer whose reader it fuzzes (core/CMakeLists.txt).
set(volume_targets nrrd raw exr nifti dicom zarr)
set(mesh_targets tet draco)
set(targets ${volume_targets} ${mesh_targets})
if(TARGET ariso_service)
  list(APPEND targets request catalog)
endif()
foreach(name ${targets})
  if(ARISO_FUZZ)
    add_executable(fuzz_${name} ${name}_fuzz.cc)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_${name} ${name}_fuzz.cc replay_main.cc)
    add_test(NAME Fuzz.${name}CorpusAndMutations
             COMMAND fuzz_${name} --seconds 5 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(Fuzz.${name}CorpusAndMutations PROPERTIES LABELS core)
  endif()
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(name IN_LIST volume_targets)
    target_link_libraries(fuzz_${name} PRIVATE ariso_volumes ariso_warnings)
  elseif(name IN_LIST mesh_targets)
    target_link_libraries(fuzz_${name} PRIVATE ariso_meshes ariso_warnings)
  else()
    target_link_libraries(fuzz_${name} PRIVATE ariso_core ariso_warnings)
  endif()
endforeach()
if(TARGET ariso_service)
  target_link_libraries(fuzz_request PRIVATE ariso_proto_convert)
  target_link_libraries(fuzz_catalog PRIVATE ariso_service)
endif()
