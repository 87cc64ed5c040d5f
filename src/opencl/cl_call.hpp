// Error translation for the OpenCL C API: every failing call becomes a
// pointjet::OpenCLError that names the call, the numeric code and its symbolic name.
#pragma once
#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>

#include <string>

namespace pointjet::detail {

// "CL_INVALID_VALUE" etc.; "unknown OpenCL error" for codes outside the standard set.
const char* cl_error_name(cl_int code);

// Throws OpenCLError(call, code, name [+ ": " + detail]) when code != CL_SUCCESS.
void cl_check(cl_int code, const char* call, const std::string& detail = {});

}  // namespace pointjet::detail
