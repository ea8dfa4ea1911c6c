// no_opencl.cpp: make_backend and list_opencl_devices for a build without OpenCL headers: the
// OpenCL backend is then never available, and asking for it falls back to the CPU.
#include "kernels/backend.h"

namespace feaprep::kernels {

std::vector<OpenClDevice> list_opencl_devices(std::string* why) {
  if (why) *why = "this feaprep was built without OpenCL";
  return {};
}

std::unique_ptr<Backend> make_backend(const BackendRequest& req, std::string* notice) {
  notice->clear();
  check_request(req);
  if (req.kind != "cpu") *notice = "OpenCL backend not available (this feaprep was built without OpenCL); using the CPU backend";
  return make_cpu_backend(req.threads);
}

}  // namespace feaprep::kernels
