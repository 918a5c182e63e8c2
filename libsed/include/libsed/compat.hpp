#pragma once
// The one place where SUNDIALS 6 and 7 differ for libsed: the communicator argument of
// SUNContext_Create and how error printing is switched off (libsed reports errors itself).
// Use sunrealtype (both versions) rather than realtype (gone in 7).
#include <cvode/cvode.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>

#include <stdexcept>

namespace sed::sundials {

/// RAII SUNDIALS context.
class Context {
 public:
  Context() {
#if SUNDIALS_VERSION_MAJOR >= 7
    const int flag = SUNContext_Create(SUN_COMM_NULL, &ctx_);
#else
    const int flag = SUNContext_Create(nullptr, &ctx_);
#endif
    if (flag != 0) throw std::runtime_error("SUNDIALS: could not create a context");
  }
  ~Context() { SUNContext_Free(&ctx_); }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  operator SUNContext() const { return ctx_; }

 private:
  SUNContext ctx_ = nullptr;
};

/// Stops SUNDIALS printing its own error messages (they reach the user as exceptions instead).
inline void silence(void* cvode_mem, SUNContext ctx) {
#if SUNDIALS_VERSION_MAJOR >= 7
  (void)cvode_mem;
  SUNContext_ClearErrHandlers(ctx);
#else
  (void)ctx;
  CVodeSetErrFile(cvode_mem, nullptr);
#endif
}

}  // namespace sed::sundials
