// The RTAI calls a user-space emulation cannot give meaning to (interrupt handlers, the RTC, the
// kernel's own timers and signal hooks, netrpc between machines, the FIFO devices, comedi's kernel
// drivers, raw LXRT syscalls): each returns RTAI's "not supported" answer (-ENOSYS, NULL, or nothing for void calls)
// and says so once on stderr, naming what to use instead. Also rt_printk (user space: stderr), the
// Linux syscall server (not needed: a reflex hard task may call Linux directly) and the scheduler
// lock (approximated by the highest RTAI priority). See rt/rtai/README.md, "not supported".
#include <sched.h>
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <string>

#include "rt/rtai/core.hpp"
#include "rt/rtai/include/rtai_comedi.h"
#include "rt/rtai/include/rtai_fifos.h"
#include "rt/rtai/include/rtai_lxrt.h"
#include "rt/rtai/include/rtai_msg.h"
#include "rt/rtai/include/rtai_netrpc.h"

using namespace reflex::rtai;

namespace {

int say_enosys(const char* what, const char* why, const char* instead) {
  const std::string m = std::string(what) + why + "; reflex's user-space RTAI returns -ENOSYS" +
                        (instead && *instead ? std::string(". ") + instead : std::string());
  warn_once(what, m.c_str());
  return -ENOSYS;
}

int no_kernel(const char* what, const char* instead) { return say_enosys(what, " needs a kernel RTAI", instead); }
int not_yet(const char* what, const char* instead) { return say_enosys(what, " is not implemented", instead); }

constexpr const char* kIrq = "Handle the device from a thread (poll/read on its fd, or a UIO/GPIO character device)";
constexpr const char* kNet = "netrpc links RTAI kernels over a network; use a socket or DDS between machines";
constexpr const char* kFifo =
    "RTAI's FIFOs are its kernel module's /dev/rtf devices; use a mailbox, shared memory or a pipe";
constexpr const char* kComedi = "Use comedilib (libcomedi) directly from the task: its calls are ordinary syscalls";

int vprint(const char* format, va_list ap) {
  char buf[VSNPRINTF_BUF_SIZE];  // RTAI's rt_printk formats into 256 bytes too
  const int n = std::vsnprintf(buf, sizeof buf, format, ap);
  if (n > 0) {
    const std::size_t len = static_cast<std::size_t>(n) < sizeof buf ? static_cast<std::size_t>(n) : sizeof buf - 1;
    (void)!::write(STDERR_FILENO, buf, len);  // one write: lines of different tasks never interleave
  }
  return n;
}

int g_sched_lock_depth = 0;
int g_sched_lock_saved = 0;

}  // namespace

extern "C" {

int rt_printk(const char* format, ...) {
  va_list ap;
  va_start(ap, format);
  const int n = vprint(format, ap);
  va_end(ap);
  return n;
}

int rtai_print_to_screen(const char* format, ...) {
  va_list ap;
  va_start(ap, format);
  const int n = vprint(format, ap);
  va_end(ap);
  return n;
}

// ---- interrupts, RTC, kernel timers and hooks ----

int rt_request_irq(unsigned, int (*)(unsigned, void*), void*, int) { return no_kernel("rt_request_irq", kIrq); }
int rt_release_irq(unsigned) { return no_kernel("rt_release_irq", kIrq); }
int rt_irq_wait(unsigned) { return no_kernel("rt_irq_wait", kIrq); }
int rt_irq_wait_if(unsigned) { return no_kernel("rt_irq_wait_if", kIrq); }
int rt_irq_wait_until(unsigned, RTIME) { return no_kernel("rt_irq_wait_until", kIrq); }
int rt_irq_wait_timed(unsigned, RTIME) { return no_kernel("rt_irq_wait_timed", kIrq); }
int rt_irq_signal(unsigned) { return no_kernel("rt_irq_signal", kIrq); }
int rt_request_irq_task(unsigned, void*, int, int) { return no_kernel("rt_request_irq_task", kIrq); }
int rt_release_irq_task(unsigned) { return no_kernel("rt_release_irq_task", kIrq); }
void rt_pend_linux_irq(unsigned) { no_kernel("rt_pend_linux_irq", kIrq); }
void rt_request_rtc(int, void*) { no_kernel("rt_request_rtc", "Use a periodic task (rt_task_make_periodic)"); }
void rt_release_rtc(void) { no_kernel("rt_release_rtc", ""); }
void start_rt_apic_timers(struct apic_timer_setup_data*, unsigned int) {
  no_kernel("start_rt_apic_timers", "start_rt_timer is all a user-space program needs");
}
void rt_spv_RMS(int) { no_kernel("rt_spv_RMS", "Linux SCHED_FIFO priorities are set by rt_task_init_schmod"); }
void rt_task_set_resume_end_times(RTIME, RTIME) {
  no_kernel("rt_task_set_resume_end_times", "EDF needs the kernel scheduler; use SCHED_FIFO priorities");
}
int rt_task_signal_handler(RT_TASK*, void (*handler)(void)) {
  return handler ? no_kernel("rt_task_signal_handler", "Use a Linux signal handler (sigaction)") : 0;
}
int rt_usp_signal_handler(void (*)(void)) { return no_kernel("rt_usp_signal_handler", "Use sigaction"); }
int rt_get_linux_signal(RT_TASK*) { return no_kernel("rt_get_linux_signal", "Use sigaction"); }
int rt_get_errno(RT_TASK*) { return no_kernel("rt_get_errno", "Read errno in the task"); }
int rt_set_linux_signal_handler(RT_TASK*, void (*)(int)) { return no_kernel("rt_set_linux_signal_handler", "Use sigaction"); }
void rt_boom(void) { no_kernel("rt_boom", ""); }
void rt_mmgr_stats(void) { no_kernel("rt_mmgr_stats", ""); }
void rt_stomp(void) { no_kernel("rt_stomp", ""); }
RT_TASK* ftask_init(unsigned long, int) {
  no_kernel("ftask_init", "Use rt_task_init_schmod");
  return nullptr;
}
RTIME start_ftimer(long, long) { return no_kernel("start_ftimer", "Use start_rt_timer"); }
RTIME stop_ftimer(void) { return no_kernel("stop_ftimer", "Use stop_rt_timer"); }
int kernel_calibrator(int, int, int) { return no_kernel("kernel_calibrator", "Use reflex-latency"); }

union rtai_lxrt_t rtai_lxrt(short int, short int, int srq, void*) {
  union rtai_lxrt_t r;
  r.rt = 0;
  char what[48];
  std::snprintf(what, sizeof what, "rtai_lxrt(srq %d)", srq);
  r.i[LOW] = no_kernel(what, "Raw LXRT requests go to RTAI's kernel modules; call the rt_* function instead");
  return r;
}

// ---- the Linux syscall server: not needed, a reflex task calls Linux itself ----

int rt_set_linux_syscall_mode(int mode, void (*)(long, long)) {
  if (mode == ASYNC_LINUX_SYSCALL)
    warn_once("async-syscalls", "rt_set_linux_syscall_mode(ASYNC_LINUX_SYSCALL): syscalls of reflex tasks always run "
                                "synchronously in the task (no server needed)");
  return SYNC_LINUX_SYSCALL;
}

void* rt_create_linux_syscall_server(RT_TASK* task, int /*mode*/, void (*)(long, long), int /*nr_bufd_async_calls*/) {
  return task ? task : reinterpret_cast<void*>(rt_whoami());  // non-NULL: "the server is there"
}

void rt_destroy_linux_syscall_server(RT_TASK*) {}

// ---- the scheduler lock: the caller runs at the highest RTAI priority until unlocked ----

void rt_sched_lock(void) {
  RT_TASK* me = rt_whoami();
  if (!me) return;
  if (g_sched_lock_depth++ == 0) g_sched_lock_saved = rt_change_prio(me, RT_SCHED_HIGHEST_PRIORITY);
}

void rt_sched_unlock(void) {
  RT_TASK* me = rt_whoami();
  if (!me || g_sched_lock_depth == 0) return;
  if (--g_sched_lock_depth == 0 && g_sched_lock_saved >= 0) rt_change_prio(me, g_sched_lock_saved);
}

// ---- proxies and the QNX-like calls: not done yet ----

constexpr const char* kQnx = "Use rt_rpcx / rt_receivex / rt_returnx (what RTAI builds them on)";
RT_TASK* rt_proxy_attach(RT_TASK*, void*, int, int) {
  not_yet("rt_proxy_attach", kQnx);
  return nullptr;
}
int rt_proxy_detach(RT_TASK*) { return not_yet("rt_proxy_detach", kQnx); }
RT_TASK* rt_trigger(RT_TASK*) {
  not_yet("rt_trigger", kQnx);
  return nullptr;
}
int rt_Send(pid_t, void*, void*, size_t, size_t) { return not_yet("rt_Send", kQnx); }
pid_t rt_Receive(pid_t, void*, size_t, size_t*) { return not_yet("rt_Receive", kQnx); }
pid_t rt_Creceive(pid_t, void*, size_t, size_t*, RTIME) { return not_yet("rt_Creceive", kQnx); }
pid_t rt_Reply(pid_t, void*, size_t) { return not_yet("rt_Reply", kQnx); }
pid_t rt_Proxy_attach(pid_t, void*, int, int) { return not_yet("rt_Proxy_attach", kQnx); }
pid_t rt_Proxy_detach(pid_t) { return not_yet("rt_Proxy_detach", kQnx); }
pid_t rt_Trigger(pid_t) { return not_yet("rt_Trigger", kQnx); }
pid_t rt_Alias_attach(const char*) { return not_yet("rt_Alias_attach", kQnx); }
pid_t rt_Name_locate(const char*, const char*) { return not_yet("rt_Name_locate", kQnx); }
int rt_Name_detach(pid_t) { return not_yet("rt_Name_detach", kQnx); }

// ---- netrpc: between machines only; node 0 (local) calls are inline in rtai_netrpc.h ----

unsigned long ddn2nl(const char*) { return static_cast<unsigned long>(no_kernel("ddn2nl", kNet)) & 0; }
unsigned long rt_set_this_node(const char*, unsigned long, int) { return static_cast<unsigned long>(no_kernel("rt_set_this_node", kNet)) & 0; }
int rt_request_port(unsigned long) { return no_kernel("rt_request_port", kNet); }
int rt_request_port_id(unsigned long, long) { return no_kernel("rt_request_port_id", kNet); }
int rt_request_port_mbx(unsigned long, void*) { return no_kernel("rt_request_port_mbx", kNet); }
int rt_request_hard_port(unsigned long) { return no_kernel("rt_request_hard_port", kNet); }
int rt_request_soft_port(unsigned long) { return no_kernel("rt_request_soft_port", kNet); }
int rt_release_port(unsigned long, int) { return no_kernel("rt_release_port", kNet); }
int rt_waiting_return(unsigned long, int) { return no_kernel("rt_waiting_return", kNet); }
int rt_sync_net_rpc(unsigned long, int) { return no_kernel("rt_sync_net_rpc", kNet); }
void* rt_get_net_rpc_ret(MBX*, unsigned long long*, unsigned long long*, void*, unsigned long long*, RTIME, int) {
  no_kernel("rt_get_net_rpc_ret", kNet);
  return nullptr;
}
int rt_set_netrpc_timeout(int, RTIME) { return no_kernel("rt_set_netrpc_timeout", kNet); }
int rt_send_req_rel_port(unsigned long, int, unsigned long, MBX*, int) { return no_kernel("rt_send_req_rel_port", kNet); }
int reflex_rtai_netrpc_remote(const char* what) { return no_kernel(what, kNet); }

// ---- RTAI FIFOs: the /dev/rtf character devices of RTAI's kernel module ----

int rtf_create(unsigned int, int) { return no_kernel("rtf_create", kFifo); }
int rtf_destroy(unsigned int) { return no_kernel("rtf_destroy", kFifo); }
int rtf_put(unsigned int, const void*, int) { return no_kernel("rtf_put", kFifo); }
int rtf_put_if(unsigned int, const void*, int) { return no_kernel("rtf_put_if", kFifo); }
int rtf_ovrwr_put(unsigned int, const void*, int) { return no_kernel("rtf_ovrwr_put", kFifo); }
int rtf_get(unsigned int, void*, int) { return no_kernel("rtf_get", kFifo); }
int rtf_get_if(unsigned int, void*, int) { return no_kernel("rtf_get_if", kFifo); }
int rtf_get_avbs(unsigned int) { return no_kernel("rtf_get_avbs", kFifo); }
int rtf_get_frbs(unsigned int) { return no_kernel("rtf_get_frbs", kFifo); }
int rtf_reset_lxrt(unsigned int) { return no_kernel("rtf_reset_lxrt", kFifo); }
int rtf_resize_lxrt(unsigned int, int) { return no_kernel("rtf_resize_lxrt", kFifo); }
int rtf_sem_init_lxrt(unsigned int, int) { return no_kernel("rtf_sem_init_lxrt", kFifo); }
int rtf_sem_post_lxrt(unsigned int) { return no_kernel("rtf_sem_post_lxrt", kFifo); }
int rtf_sem_trywait_lxrt(unsigned int) { return no_kernel("rtf_sem_trywait_lxrt", kFifo); }
int rtf_sem_destroy_lxrt(unsigned int) { return no_kernel("rtf_sem_destroy_lxrt", kFifo); }
int rtf_named_create_lxrt(const char*, int) { return no_kernel("rtf_named_create_lxrt", kFifo); }
int rtf_create_named_lxrt(const char*) { return no_kernel("rtf_create_named_lxrt", kFifo); }
int rtf_getfifobyname_lxrt(const char*) { return no_kernel("rtf_getfifobyname_lxrt", kFifo); }
int rtf_reset(int) { return no_kernel("rtf_reset", kFifo); }
int rtf_resize(int, int) { return no_kernel("rtf_resize", kFifo); }
int rtf_suspend_timed(int, int) { return no_kernel("rtf_suspend_timed", kFifo); }
int rtf_open_sized(const char*, int, int) { return no_kernel("rtf_open_sized", kFifo); }
int rtf_evdrp(int, void*, int) { return no_kernel("rtf_evdrp", kFifo); }
int rtf_read_all_at_once(int, void*, int) { return no_kernel("rtf_read_all_at_once", kFifo); }
int rtf_read_timed(int, void*, int, int) { return no_kernel("rtf_read_timed", kFifo); }
int rtf_read_if(int, void*, int) { return no_kernel("rtf_read_if", kFifo); }
int rtf_write_timed(int, void*, int, int) { return no_kernel("rtf_write_timed", kFifo); }
int rtf_overwrite(int, void*, int) { return no_kernel("rtf_overwrite", kFifo); }
int rtf_write_if(int, void*, int) { return no_kernel("rtf_write_if", kFifo); }
int rtf_sem_init(int, int) { return no_kernel("rtf_sem_init", kFifo); }
int rtf_sem_wait(int) { return no_kernel("rtf_sem_wait", kFifo); }
int rtf_sem_trywait(int) { return no_kernel("rtf_sem_trywait", kFifo); }
int rtf_sem_timed_wait(int, int) { return no_kernel("rtf_sem_timed_wait", kFifo); }
int rtf_sem_post(int) { return no_kernel("rtf_sem_post", kFifo); }
int rtf_sem_destroy(int) { return no_kernel("rtf_sem_destroy", kFifo); }
int rtf_set_async_sig(int, int) { return no_kernel("rtf_set_async_sig", kFifo); }
int rtf_getfifobyname(const char*) { return no_kernel("rtf_getfifobyname", kFifo); }
int rtf_named_create(const char*, int) { return no_kernel("rtf_named_create", kFifo); }
int rtf_create_named(const char*) { return no_kernel("rtf_create_named", kFifo); }

// ---- comedi's kernel interface (kcomedi) ----

void* comedi_open(const char*) {
  no_kernel("comedi_open", kComedi);
  return nullptr;
}
int comedi_close(void*) { return no_kernel("comedi_close", kComedi); }
int comedi_lock(void*, unsigned int) { return no_kernel("comedi_lock", kComedi); }
int comedi_unlock(void*, unsigned int) { return no_kernel("comedi_unlock", kComedi); }
int comedi_cancel(void*, unsigned int) { return no_kernel("comedi_cancel", kComedi); }
int comedi_register_callback(void*, unsigned int, unsigned int, int (*)(unsigned int, void*), void*) {
  return no_kernel("comedi_register_callback", kComedi);
}
int comedi_command(void*, comedi_cmd*) { return no_kernel("comedi_command", kComedi); }
int comedi_command_test(void*, comedi_cmd*) { return no_kernel("comedi_command_test", kComedi); }
int comedi_trigger(void*, unsigned int, comedi_trig*) { return no_kernel("comedi_trigger", kComedi); }
int comedi_data_write(void*, unsigned int, unsigned int, unsigned int, unsigned int, lsampl_t) {
  return no_kernel("comedi_data_write", kComedi);
}
int comedi_data_read(void*, unsigned int, unsigned int, unsigned int, unsigned int, lsampl_t*) {
  return no_kernel("comedi_data_read", kComedi);
}
int comedi_data_read_delayed(void*, unsigned int, unsigned int, unsigned int, unsigned int, lsampl_t*, unsigned int) {
  return no_kernel("comedi_data_read_delayed", kComedi);
}
int comedi_data_read_hint(void*, unsigned int, unsigned int, unsigned int, unsigned int) {
  return no_kernel("comedi_data_read_hint", kComedi);
}
int comedi_dio_config(void*, unsigned int, unsigned int, unsigned int) { return no_kernel("comedi_dio_config", kComedi); }
int comedi_dio_read(void*, unsigned int, unsigned int, unsigned int*) { return no_kernel("comedi_dio_read", kComedi); }
int comedi_dio_write(void*, unsigned int, unsigned int, unsigned int) { return no_kernel("comedi_dio_write", kComedi); }
int comedi_dio_bitfield(void*, unsigned int, unsigned int, unsigned int*) { return no_kernel("comedi_dio_bitfield", kComedi); }
int comedi_get_n_subdevices(void*) { return no_kernel("comedi_get_n_subdevices", kComedi); }
int comedi_get_version_code(void*) { return no_kernel("comedi_get_version_code", kComedi); }
int comedi_get_subdevice_type(void*, unsigned int) { return no_kernel("comedi_get_subdevice_type", kComedi); }
int comedi_find_subdevice_by_type(void*, int, unsigned int) { return no_kernel("comedi_find_subdevice_by_type", kComedi); }
int comedi_get_n_channels(void*, unsigned int) { return no_kernel("comedi_get_n_channels", kComedi); }
lsampl_t comedi_get_maxdata(void*, unsigned int, unsigned int) {
  no_kernel("comedi_get_maxdata", kComedi);
  return 0;
}
int comedi_get_n_ranges(void*, unsigned int, unsigned int) { return no_kernel("comedi_get_n_ranges", kComedi); }
int comedi_do_insn(void*, comedi_insn*) { return no_kernel("comedi_do_insn", kComedi); }
int comedi_do_insnlist(void*, comedi_insnlist*) { return no_kernel("comedi_do_insnlist", kComedi); }
int comedi_poll(void*, unsigned int) { return no_kernel("comedi_poll", kComedi); }
long rt_comedi_wait(unsigned int*) { return no_kernel("rt_comedi_wait", kComedi); }
long rt_comedi_wait_if(unsigned int*) { return no_kernel("rt_comedi_wait_if", kComedi); }
long rt_comedi_wait_until(RTIME, unsigned int*) { return no_kernel("rt_comedi_wait_until", kComedi); }
long rt_comedi_wait_timed(RTIME, unsigned int*) { return no_kernel("rt_comedi_wait_timed", kComedi); }

}  // extern "C"
