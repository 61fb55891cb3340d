# avp_find_opencv_modules(MAJOR module...)
#   Finds OpenCV's headers (opencv4/opencv2/...) and, per module, libopencv_<module>.so, as
#   Debian's libopencv-<module>-dev packages install them, and defines the IMPORTED target
#   opencv_<module> for each (the name OpenCV's own CMake package gives it). Imported include
#   directories are system includes, which keeps OpenCV's C++20 deprecation warnings out of
#   -Werror builds. Fails unless the headers are OpenCV MAJOR.x.
function(avp_find_opencv_modules major)
  find_path(AVP_OPENCV_INCLUDE_DIR opencv2/core/version.hpp PATH_SUFFIXES opencv4 REQUIRED)
  file(STRINGS ${AVP_OPENCV_INCLUDE_DIR}/opencv2/core/version.hpp version_lines
       REGEX "^#define CV_VERSION_(MAJOR|MINOR|REVISION) +[0-9]+")
  set(version "")
  foreach(line IN LISTS version_lines)
    string(REGEX REPLACE ".* ([0-9]+)$" "\\1" number "${line}")
    list(APPEND version ${number})
  endforeach()
  list(GET version 0 found_major)
  if(NOT found_major EQUAL major)
    message(FATAL_ERROR "OpenCV ${major}.x needed, found ${version} in ${AVP_OPENCV_INCLUDE_DIR}")
  endif()
  string(REPLACE ";" "." version "${version}")
  foreach(module IN LISTS ARGN)
    find_library(AVP_OPENCV_${module}_LIBRARY opencv_${module} REQUIRED)
    if(NOT TARGET opencv_${module})
      add_library(opencv_${module} SHARED IMPORTED GLOBAL)
      set_target_properties(opencv_${module} PROPERTIES
        IMPORTED_LOCATION ${AVP_OPENCV_${module}_LIBRARY}
        INTERFACE_INCLUDE_DIRECTORIES ${AVP_OPENCV_INCLUDE_DIR})
    endif()
  endforeach()
  message(STATUS "OpenCV ${version}: ${ARGN} in ${AVP_OPENCV_INCLUDE_DIR}")
endfunction()
