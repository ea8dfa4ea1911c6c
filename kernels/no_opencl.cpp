// no_opencl.cpp: make_backend and list_opencl_devices for a build without OpenCL headers: the
// OpenCL backend is then never available, and asking for it falls back to the CPU.
#include <stdexcept>

#include "kernels/backend.h"

namespace feaprep::kernels {

std::vector<OpenClDevice> list_opencl_devices(std::string* why) {
  if (why) *why = "this feaprep was built without OpenCL";
  return {};
}

std::unique_ptr<Backend> make_backend(const BackendRequest& req, std::string* notice) {
  notice->clear();
  if (req.kind != "cpu" && req.kind != "opencl" && req.kind != "auto")
    throw std::invalid_argument("backend '" + req.kind + "': expected cpu, opencl or auto");
  if (req.precision != "auto" && req.precision != "double" && req.precision != "float")
    throw std::invalid_argument("precision '" + req.precision + "': expected auto, double or float");
  if (req.kind != "cpu") *notice = "OpenCL backend not available (this feaprep was built without OpenCL); using the CPU backend";
  return make_cpu_backend(req.threads);
}

}  // namespace feaprep::kernels
