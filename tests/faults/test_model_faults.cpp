// Malformed robot descriptions must give a clear error, never a hang.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <new>
#include <stdexcept>
#include <string>

#include "nudge/model/urdf.hpp"

namespace {

// Runs from_urdf_string in a child process with a 5 s alarm and a 1 GB address-space limit,
// so a hang or runaway allocation fails this test instead of the machine. Child exit codes:
// 0 = std::invalid_argument / runtime_error thrown (wanted), 1 = a model was returned,
// 2 = another exception, 3 = std::bad_alloc (runaway allocation); killed by SIGALRM = hang.
int load_in_child(const std::string& xml, const std::string& base, const std::string& tip) {
  const pid_t pid = fork();
  if (pid == 0) {
    alarm(5);
#ifndef __SANITIZE_ADDRESS__  // ASan has reserved its shadow memory: an RLIMIT_AS would break it
    rlimit lim{1UL << 30, 1UL << 30};
    setrlimit(RLIMIT_AS, &lim);
#endif
    try {
      nudge::model::from_urdf_string(xml, base, tip);
      _exit(1);
    } catch (const std::invalid_argument&) {
      _exit(0);
    } catch (const std::runtime_error&) {
      _exit(0);
    } catch (const std::bad_alloc&) {
      _exit(3);
    } catch (...) {
      _exit(2);
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WEXITSTATUS(status);
}

}  // namespace

// A joint whose parent is its own child makes a cycle in the link tree. Found by fuzz_urdf
// (fuzz/regressions/urdf/self_parent_joint.txt: the UR5 with wrist_3_joint's parent changed to
// its child). src/model/urdf.cpp, build(): the walk from the tip up to the base
// (`while (link->name != base_link) { ...; link = link->getParent(); }`) has no visited
// check, so it looped forever and `joints` grew without bound (fixed in 50fc4c8).
TEST(ModelFaults, CyclicUrdfIsRejectedNotAHang) {
  const std::string xml = R"(<robot name="cyc">
  <link name="a"/><link name="b"/>
  <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="b"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
</robot>)";
  const int r = load_in_child(xml, "a", "b");
  EXPECT_EQ(r, 0) << (r == 128 + SIGALRM ? "from_urdf_string did not return within 5 s (infinite loop)"
                      : r == 3            ? "std::bad_alloc: the endless walk grew its joint list to the 1 GB limit"
                                          : "unexpected result " + std::to_string(r));
}
