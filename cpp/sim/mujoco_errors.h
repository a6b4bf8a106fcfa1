// MuJoCo's errors and warnings as C++ exceptions.
//
// MuJoCo reports through two process-wide hooks: mju_user_error (fatal; MuJoCo must not continue in
// the call that raised it) and mju_user_warning. We install handlers that record the text per thread;
// an error inside a call made through call_guarded() jumps back out of MuJoCo (longjmp: MuJoCo's
// engine is C, so no destructors are skipped on the MuJoCo side) and becomes a MujocoError. MuJoCo's
// default error handler would exit the process; ours never does.
#pragma once

#include <mujoco/mujoco.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace baxter::sim {

// A MuJoCo error or warning; what() carries MuJoCo's own text.
class MujocoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Installs the handlers (idempotent, thread-safe). Called by every World; call it yourself before
// using MuJoCo directly on a World's model.
void install_mujoco_handlers();

namespace detail {
bool run_with_error_jump(void (*fn)(void*), void* ctx);  // false if MuJoCo raised an error
std::string take_error_text();                           // the last error on this thread
}  // namespace detail

// Runs fn() (which must hold no objects with destructors of its own: keep it to MuJoCo calls), turning
// a MuJoCo error raised inside into a MujocoError("MuJoCo error in <what>: <MuJoCo's text>").
template <class F>
void call_guarded(const char* what, F&& fn) {
  install_mujoco_handlers();
  auto trampoline = [](void* p) { (*static_cast<F*>(p))(); };
  if (!detail::run_with_error_jump(trampoline, &fn)) {
    throw MujocoError(std::string("MuJoCo error in ") + what + ": " + detail::take_error_text());
  }
}

// Warnings MuJoCo printed on this thread since the last call (its mju_user_warning text), cleared.
std::vector<std::string> take_warning_texts();

// Checks d->warning after a step: if any counter is set, throws MujocoError with MuJoCo's text for
// each warning raised (and clears the counters, so the next warning is reported again).
void throw_if_warned(mjData* d, const char* what);

// Clears d->warning's counters (MuJoCo only prints a warning the first time its counter is zero).
void clear_warnings(mjData* d);

}  // namespace baxter::sim
