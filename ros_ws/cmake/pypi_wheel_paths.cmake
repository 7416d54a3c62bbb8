# Injected into every CMake package of the workspace by ros_ws/setup.sh
# (colcon --cmake-args -DCMAKE_PROJECT_INCLUDE=<this file>).
#
# The ROS 2 Jazzy wheels on PyPI export CMake targets whose include
# directories name the Python and numpy headers of the machine the wheels were
# built on (/opt/python/cp311-cp311/...).  CMake refuses imported targets with
# non-existent include paths, so every rosidl package built against the wheels
# fails.  At the end of the package's top-level CMakeLists (deferred call) this
# rewrites such paths to this interpreter's Python and numpy include folders.
# On a regular ROS install no path matches and nothing changes.

if(NOT DEFINED TAIL_PYTHON_INCLUDE_DIR OR NOT DEFINED TAIL_NUMPY_INCLUDE_DIR)
  message(FATAL_ERROR "pypi_wheel_paths.cmake needs -DTAIL_PYTHON_INCLUDE_DIR and -DTAIL_NUMPY_INCLUDE_DIR")
endif()

function(tail_fix_wheel_include_paths)
  get_directory_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_fixed "")
    set(_changed FALSE)
    foreach(_dir IN LISTS _dirs)
      if(NOT EXISTS "${_dir}" AND _dir MATCHES "/numpy/(_core|core)/include$")
        set(_dir "${TAIL_NUMPY_INCLUDE_DIR}")
        set(_changed TRUE)
      elseif(NOT EXISTS "${_dir}" AND _dir MATCHES "/include/python3\\.[0-9]+$")
        set(_dir "${TAIL_PYTHON_INCLUDE_DIR}")
        set(_changed TRUE)
      endif()
      list(APPEND _fixed "${_dir}")
    endforeach()
    if(_changed)
      set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_fixed}")
    endif()
  endforeach()
endfunction()

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL tail_fix_wheel_include_paths)
endif()
