# feaprep_check: independent CGAL-only verifier of a simplified surface (see cgal_check.cpp).
# Links nothing from feaprep and nothing from OpenMesh, on purpose. Included from
# tests/CMakeLists.txt; the caller must already have done find_package(nlohmann_json).
# (CGAL ships a FindOpenMesh.cmake that would shadow OpenMesh's config; the top level finds
# OpenMesh with NO_MODULE before this, so finding CGAL here is harmless.)
find_package(CGAL REQUIRED)

# In a sanitizer build (FEAPREP_SANITIZE) the checker stays uninstrumented: it is the
# independent oracle, not code under test, and its CGAL templates under UBSan made it the
# slowest file of CI by far (-O3 with address,undefined: 285 s for this one file, against 35 s
# without; measured 2026-12-15).
if(FEAPREP_SANITIZE)
  get_directory_property(_opts COMPILE_OPTIONS)
  list(REMOVE_ITEM _opts -fsanitize=${FEAPREP_SANITIZE} -fno-sanitize-recover=all)
  set_directory_properties(PROPERTIES COMPILE_OPTIONS "${_opts}")
  get_directory_property(_link LINK_OPTIONS)
  list(REMOVE_ITEM _link -fsanitize=${FEAPREP_SANITIZE})
  set_directory_properties(PROPERTIES LINK_OPTIONS "${_link}")
endif()

# FEAPREP_CHECK_EXE: a feaprep_check built elsewhere, used instead of building one. The sanitizer
# builds take the plain build's (scripts/sanitize.sh): the checker is uninstrumented in them
# anyway, and CGAL's templates are half a minute of a 2-core machine's time per build.
set(FEAPREP_CHECK_EXE "" CACHE FILEPATH "An already built feaprep_check to use (empty: build it)")
if(FEAPREP_CHECK_EXE)
  if(NOT EXISTS "${FEAPREP_CHECK_EXE}")
    message(FATAL_ERROR "FEAPREP_CHECK_EXE: ${FEAPREP_CHECK_EXE} does not exist")
  endif()
  add_executable(feaprep_check IMPORTED GLOBAL)
  set_target_properties(feaprep_check PROPERTIES IMPORTED_LOCATION "${FEAPREP_CHECK_EXE}")
else()
  add_executable(feaprep_check cgal_check.cpp)
  target_compile_features(feaprep_check PRIVATE cxx_std_20)
  target_link_libraries(feaprep_check PRIVATE CGAL::CGAL nlohmann_json::nlohmann_json)
endif()

# Self-checks: every shipped part, compared with itself, passes with a zero zone.
set(_feaprep_check_parts
  ${CMAKE_CURRENT_SOURCE_DIR}/../data/parts/fandisk.obj
  ${CMAKE_CURRENT_SOURCE_DIR}/../data/parts/anc101.off
  ${CMAKE_CURRENT_SOURCE_DIR}/../data/parts/rocker-arm.obj
  ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/bracket/bracket_20k.stl)
foreach(_part IN LISTS _feaprep_check_parts)
  get_filename_component(_name ${_part} NAME_WE)
  add_test(NAME feaprep_check.identity.${_name}
           COMMAND feaprep_check --original ${_part} --simplified ${_part} --zone 0 --volume-tol 0)
endforeach()
