#include "sim/mujoco_errors.h"

#include <csetjmp>
#include <cstdio>
#include <mutex>

namespace baxter::sim {
namespace {

thread_local std::jmp_buf* t_jump = nullptr;
thread_local std::string t_error;
thread_local std::vector<std::string> t_warnings;

void on_mujoco_error(const char* msg) {
  t_error = msg ? msg : "(no message)";
  if (t_jump) std::longjmp(*t_jump, 1);
  // Outside call_guarded MuJoCo would go on in a broken state, and its default handler exits the
  // process. Neither is acceptable; an exception is the least bad (MuJoCo 2.2 is built with unwind
  // tables on amd64). Callers should use call_guarded.
  throw MujocoError(std::string("MuJoCo error (outside call_guarded): ") + t_error);
}

void on_mujoco_warning(const char* msg) {
  if (t_warnings.size() < 64) t_warnings.emplace_back(msg ? msg : "(no message)");
}

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = on_mujoco_error;
    mju_user_warning = on_mujoco_warning;
  });
}

namespace detail {

bool run_with_error_jump(void (*fn)(void*), void* ctx) {
  std::jmp_buf buf;
  std::jmp_buf* previous = t_jump;
  t_jump = &buf;
  if (setjmp(buf) == 0) {
    fn(ctx);
    t_jump = previous;
    return true;
  }
  t_jump = previous;
  return false;
}

std::string take_error_text() {
  std::string s;
  s.swap(t_error);
  return s;
}

}  // namespace detail

std::vector<std::string> take_warning_texts() {
  std::vector<std::string> w;
  w.swap(t_warnings);
  return w;
}

void clear_warnings(mjData* d) {
  for (int i = 0; i < mjNWARNING; ++i) {
    d->warning[i].number = 0;
    d->warning[i].lastinfo = 0;
  }
}

void throw_if_warned(mjData* d, const char* what) {
  std::string text;
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number > 0) {
      if (!text.empty()) text += "; ";
      text += mju_warningText(i, d->warning[i].lastinfo);
      if (i == mjWARN_BADQACC) text += " (MuJoCo reset the simulation state)";
    }
  }
  std::vector<std::string> printed = take_warning_texts();
  if (text.empty()) return;
  std::string full = std::string("MuJoCo warning in ") + what + " at t = " + std::to_string(d->time) + ": " + text;
  for (const auto& p : printed) {
    if (full.find(p) == std::string::npos) full += " [" + p + "]";
  }
  clear_warnings(d);
  throw MujocoError(full);
}

}  // namespace baxter::sim
