# Every third-party package FaceLab builds against, as Debian 12 ships it (scripts/setup.sh installs them).
find_package(OpenCL REQUIRED)
find_package(OpenCLHeaders REQUIRED)      # must precede OpenCLHeadersCpp (its config depends on it)
find_package(OpenCLHeadersCpp REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(OpenMesh REQUIRED)           # no version file in Debian's package: never ask for a version
find_package(OpenImageIO REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)          # Embree 3.13 (Debian has no Embree 4): vertex visibility
find_package(Ceres REQUIRED)             # static on Debian ("Could NOT find METIS" is harmless): landmark init
if(FACELAB_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
