// Building programs: standard options, build errors with their log, the in-memory and on-disk caches.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "facelab/compute.h"
#include "facelab/error.h"
#include "support/test_support.h"

namespace facelab::compute {
namespace {
namespace fs = std::filesystem;

const char* kFill = R"(
__kernel void fill(__global float* out, float value) { out[get_global_id(0)] = value * 2.0f; }
)";


// Runs `fill` from `program` on 4 floats and returns the first one.
float run_fill(Context& context, const cl::Program& program, float value) {
  cl_int status = CL_SUCCESS;
  cl::Kernel kernel(program, "fill", &status);
  check(status, "creating fill");
  cl::Buffer out(context.context(), CL_MEM_WRITE_ONLY, 4 * sizeof(float));
  kernel.setArg(0, out);
  kernel.setArg(1, value);
  check(context.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(4)), "running fill");
  float result[4] = {};
  check(context.queue().enqueueReadBuffer(out, CL_TRUE, 0, sizeof result, result), "reading fill");
  return result[0];
}

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::exists(dir))
    for (const auto& entry : fs::directory_iterator(dir)) files.push_back(entry.path());
  return files;
}

TEST(Program, BuildsEmbeddedRigKernels) {
  Context context;
  EXPECT_NO_THROW(context.kernel("rig.cl", "rig_evaluate"));
  EXPECT_NO_THROW(context.kernel("rig.cl", "rig_evaluate_subset"));
}

TEST(Program, StandardOptionsAreOpenCL12WithoutFastMathOrMad) {
  Context context;
  const cl::Program& program = context.program_from_source("fill.cl", kFill);
  std::string options;
  check(program.getBuildInfo(context.device().device, CL_PROGRAM_BUILD_OPTIONS, &options), "options");
  EXPECT_NE(options.find("-cl-std=CL1.2"), std::string::npos) << options;
  EXPECT_EQ(options.find("fast-relaxed-math"), std::string::npos) << options;
  EXPECT_EQ(options.find("mad-enable"), std::string::npos) << options;
}

TEST(Program, ExtraOptionsReachTheCompiler) {
  Context context;
  const char* source = "__kernel void fill(__global float* out, float value) { out[0] = SCALE; }";
  cl_int status = CL_SUCCESS;
  cl::Kernel kernel(context.program_from_source("scale.cl", source, "-DSCALE=6.0f"), "fill", &status);
  EXPECT_EQ(status, CL_SUCCESS);
}

TEST(Program, SyntaxErrorIsAKernelErrorWithFileNameAndBuildLog) {
  Context context;
  const char* broken = "__kernel void broken(__global float* x) {\n  x[0] = ;\n}\n";
  try {
    context.program_from_source("broken.cl", broken);
    FAIL() << "expected a build error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kKernel);
    EXPECT_EQ(e.kernel_name(), "broken.cl");
    EXPECT_NE(std::string(e.what()).find("broken.cl"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("CL_BUILD_PROGRAM_FAILURE"), std::string::npos) << e.what();
    // The compiler's own diagnostic, with its line:column, is in the message.
    EXPECT_NE(e.message().find("expected expression"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find(":2:"), std::string::npos) << e.what();
  }
}

TEST(Program, UnknownEmbeddedFileIsAKernelErrorListingTheEmbeddedOnes) {
  Context context;
  try {
    context.program("no_such.cl");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kKernel);
    EXPECT_EQ(e.kernel_name(), "no_such.cl");
    EXPECT_NE(e.message().find("rig.cl"), std::string::npos) << e.what();
  }
}

TEST(Program, UnknownKernelNameIsAKernelError) {
  Context context;
  try {
    context.kernel("rig.cl", "no_such_kernel");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kKernel);
    EXPECT_NE(e.message().find("no_such_kernel"), std::string::npos) << e.what();
  }
}

TEST(Program, DumpKernelsPrintsTheSourceBeforeBuilding) {
  test::ScopedEnv dump("FACELAB_DUMP_KERNELS", "1");
  Context context;
  ::testing::internal::CaptureStderr();
  context.program_from_source("fill.cl", kFill);
  const std::string printed = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(printed.find("fill.cl"), std::string::npos) << printed;
  EXPECT_NE(printed.find("out[get_global_id(0)] = value * 2.0f"), std::string::npos) << printed;
}

TEST(ProgramCache, SecondRequestReturnsTheSameProgram) {
  Context context;
  const cl::Program& first = context.program("rig.cl");
  const cl::Program& second = context.program("rig.cl");
  EXPECT_EQ(&first, &second);
  EXPECT_EQ(first(), second());
}

TEST(ProgramCache, OtherOptionsBuildAnotherProgram) {
  Context context;
  const cl_program plain = context.program("rig.cl")();
  EXPECT_NE(context.program("rig.cl", "-DRIG_WIDTH=4")(), plain);
}

TEST(ProgramCache, OtherSourceUnderTheSameNameBuildsAnotherProgram) {
  Context context;
  const cl_program first = context.program_from_source("fill.cl", kFill)();
  EXPECT_NE(context.program_from_source("fill.cl", std::string(kFill) + "\n")(), first);
}

TEST(ProgramCache, WritesABinaryUnderTheCacheRootWhenPoclCacheDirIsUnset) {
  const fs::path root = test::scratch_dir();
  Context context;  // PoCL has read POCL_CACHE_DIR by now; only FaceLab sees it unset below
  test::ScopedEnv pocl("POCL_CACHE_DIR", nullptr);
  test::ScopedEnv cache("FACELAB_CACHE", root.c_str());
  context.program_from_source("fill.cl", kFill);
  const std::vector<fs::path> files = files_in(root / "programs");
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(files[0].extension(), ".bin");
  EXPECT_GT(fs::file_size(files[0]), 0u);
}

TEST(ProgramCache, LeavesTheCacheRootAloneWhenPoclCacheDirIsSet) {
  const fs::path root = test::scratch_dir();
  ASSERT_NE(std::getenv("POCL_CACHE_DIR"), nullptr) << "ctest sets POCL_CACHE_DIR";
  test::ScopedEnv cache("FACELAB_CACHE", root.c_str());
  Context context;
  context.program_from_source("fill.cl", kFill);
  EXPECT_TRUE(files_in(root / "programs").empty());
}

TEST(ProgramCache, CachedBinaryGivesAWorkingProgramInANewContext) {
  const fs::path root = test::scratch_dir();
  Context writer;
  test::ScopedEnv pocl("POCL_CACHE_DIR", nullptr);
  test::ScopedEnv cache("FACELAB_CACHE", root.c_str());
  writer.program_from_source("fill.cl", kFill);
  ASSERT_EQ(files_in(root / "programs").size(), 1u);

  Context reader;
  EXPECT_EQ(run_fill(reader, reader.program_from_source("fill.cl", kFill), 1.5f), 3.0f);
}

TEST(ProgramCache, CorruptBinaryIsRebuiltFromSource) {
  const fs::path root = test::scratch_dir();
  Context writer;
  test::ScopedEnv pocl("POCL_CACHE_DIR", nullptr);
  test::ScopedEnv cache("FACELAB_CACHE", root.c_str());
  writer.program_from_source("fill.cl", kFill);
  const std::vector<fs::path> files = files_in(root / "programs");
  ASSERT_EQ(files.size(), 1u);
  std::ofstream(files[0], std::ios::binary | std::ios::trunc) << "not a program binary";

  Context reader;
  EXPECT_EQ(run_fill(reader, reader.program_from_source("fill.cl", kFill), 2.0f), 4.0f);
  EXPECT_GT(fs::file_size(files[0]), 100u) << "the rebuilt binary replaces the corrupt one";
}

TEST(ElapsedMs, MeasuresAProfiledCommand) {
  Context context;
  cl_int status = CL_SUCCESS;
  cl::Kernel kernel(context.program_from_source("fill.cl", kFill), "fill", &status);
  cl::Buffer out(context.context(), CL_MEM_WRITE_ONLY, 1024 * sizeof(float));
  kernel.setArg(0, out);
  kernel.setArg(1, 1.0f);
  cl::Event event;
  check(context.queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(1024), cl::NullRange,
                                             nullptr, &event),
        "running fill");
  event.wait();
  const double ms = elapsed_ms(event);
  EXPECT_GE(ms, 0.0);
  EXPECT_LT(ms, 10000.0);
}

}  // namespace
}  // namespace facelab::compute
