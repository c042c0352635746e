# host/: racsd (the daemon that runs a cell) and racs-calib (calibration), C++17.
# OpenCV is linked module by module (core, imgproc, calib3d, videoio, imgcodecs)
# so that each translation unit pulls in only what it uses: compiles are slow.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc calib3d videoio imgcodecs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

set(RACS_HOST_WARNINGS -Wall -Wextra -Wpedantic -Werror)

# racs_host_core: everything without OpenCV (protocol parser, cell state machine,
# run directory, serial transport, TCP server, simulated rig, fallback planner).
file(GLOB _core CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_library(racs_host_core STATIC ${_core})
target_include_directories(racs_host_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/core)
target_link_libraries(racs_host_core PUBLIC racs_static Threads::Threads opencv_core)
target_compile_options(racs_host_core PRIVATE ${RACS_HOST_WARNINGS})

# racs_host_cv: the parts that need OpenCV beyond core (cameras, calibration).
file(GLOB _cv CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cv/*.cpp)
add_library(racs_host_cv STATIC ${_cv})
target_include_directories(racs_host_cv PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cv)
target_link_libraries(racs_host_cv PUBLIC racs_host_core Eigen3::Eigen
  opencv_core opencv_imgproc opencv_calib3d opencv_videoio opencv_imgcodecs)
target_compile_options(racs_host_cv PRIVATE ${RACS_HOST_WARNINGS})

add_executable(racsd ${CMAKE_CURRENT_SOURCE_DIR}/racsd/main.cpp)
target_link_libraries(racsd PRIVATE racs_host_cv)
add_executable(racs-calib ${CMAKE_CURRENT_SOURCE_DIR}/calib/main.cpp)
target_link_libraries(racs-calib PRIVATE racs_host_cv)
# racs-simcell: racsd's cell on the rendered virtual rig with the firmware under
# simavr (host/sim/, the end-to-end demo of issue 9; docs/demo.md).
file(GLOB _sim CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sim/*.cpp)
add_executable(racs-simcell ${_sim})
target_include_directories(racs-simcell PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/sim)
target_link_libraries(racs-simcell PRIVATE racs_host_cv)
foreach(t racsd racs-calib racs-simcell)
  target_compile_options(${t} PRIVATE ${RACS_HOST_WARNINGS})
  set_target_properties(${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
install(TARGETS racsd racs-calib RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
