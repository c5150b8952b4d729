/* rtai_fifos.h — RTAI's real-time FIFOs: not supported by reflex's user-space RTAI. RTAI's FIFOs are
 * the character devices /dev/rtf<N> of its kernel module, which a user-space emulation has not got.
 * Everything RTAI's user-space header offers is declared (the calls by FIFO number that LXRT tasks
 * use, and the calls on a /dev/rtf file descriptor), so that programs build; each call returns
 * -ENOSYS and says so once on stderr. Between a real-time task and Linux processes use a mailbox
 * (rtai_mbx.h), shared memory (rtai_shm.h) or a POSIX pipe / socket (see rt/rtai/README.md). */
#ifndef _RTAI_FIFOS_H
#define _RTAI_FIFOS_H

#include <sys/types.h>
#include <sys/stat.h>
#include <sys/ioctl.h>
#include <fcntl.h>
#include <unistd.h>
#include <stdio.h>
#include <string.h>

#include <rtai_types.h>
#include <rtai_lxrt.h>

#define MAX_FIFOS 64
#define RTAI_FIFOS_MAJOR 150
#define RTF_NAMELEN 15
#ifndef CONFIG_RTAI_FIFOS_TEMPLATE
#define CONFIG_RTAI_FIFOS_TEMPLATE "/dev/rtf%d"
#endif

/* The ioctl requests of RTAI's FIFO device, as RTAI numbers them. */
#define RESET              1
#define RESIZE             2
#define RTF_SUSPEND_TIMED  3
#define OPEN_SIZED         4
#define READ_ALL_AT_ONCE   5
#define READ_TIMED         6
#define WRITE_TIMED        7
#define RTF_SEM_INIT       8
#define RTF_SEM_WAIT       9
#define RTF_SEM_TRYWAIT    10
#define RTF_SEM_TIMED_WAIT 11
#define RTF_SEM_POST       12
#define RTF_SEM_DESTROY    13
#define SET_ASYNC_SIG      14
#define RTF_GET_N_FIFOS    15
#define RTF_GET_FIFO_INFO  16
#define RTF_CREATE_NAMED   17
#define RTF_NAME_LOOKUP    18
#define EAVESDROP          19
#define OVRWRITE           20
#define READ_IF            21
#define WRITE_IF           22
#define RTF_NAMED_CREATE   23

/* LXRT service numbers of the FIFO calls. */
#define FUN_FIFOS_LXRT_INDX 10
#define _CREATE        0
#define _DESTROY       1
#define _PUT           2
#define _GET           3
#define _RESET         4
#define _RESIZE        5
#define _SEM_INIT      6
#define _SEM_DESTRY    7
#define _SEM_POST      8
#define _SEM_TRY       9
#define _CREATE_NAMED  10
#define _GETBY_NAME    11
#define _OVERWRITE     12
#define _PUT_IF        13
#define _GET_IF        14
#define _NAMED_CREATE  15
#define _AVBS          16
#define _FRBS          17

struct rt_fifo_info_struct {
	unsigned int fifo_number;
	unsigned int size;
	unsigned int opncnt;
	int avbs, frbs;
	char name[RTF_NAMELEN + 1];
};

struct rt_fifo_get_info_struct {
	unsigned int fifo;
	unsigned int n;
	struct rt_fifo_info_struct *ptr;
};

#ifdef __cplusplus
extern "C" {
#endif

/* By FIFO number (what an LXRT task calls). */
int rtf_create(unsigned int fifo, int size);
int rtf_destroy(unsigned int fifo);
int rtf_put(unsigned int fifo, const void *buf, int count);
int rtf_put_if(unsigned int fifo, const void *buf, int count);
int rtf_ovrwr_put(unsigned int fifo, const void *buf, int count);
int rtf_get(unsigned int fifo, void *buf, int count);
int rtf_get_if(unsigned int fifo, void *buf, int count);
int rtf_get_avbs(unsigned int fifo);
int rtf_get_frbs(unsigned int fifo);
int rtf_reset_lxrt(unsigned int fifo);
int rtf_resize_lxrt(unsigned int fifo, int size);
int rtf_sem_init_lxrt(unsigned int fifo, int value);
int rtf_sem_post_lxrt(unsigned int fifo);
int rtf_sem_trywait_lxrt(unsigned int fifo);
int rtf_sem_destroy_lxrt(unsigned int fifo);
int rtf_named_create_lxrt(const char *name, int size);
int rtf_create_named_lxrt(const char *name);
int rtf_getfifobyname_lxrt(const char *name);

/* On a file descriptor of /dev/rtf<N> (what a Linux process calls). */
int rtf_reset(int fd);
int rtf_resize(int fd, int size);
int rtf_suspend_timed(int fd, int ms_delay);
int rtf_open_sized(const char *dev, int perm, int size);
int rtf_evdrp(int fd, void *buf, int count);
int rtf_read_all_at_once(int fd, void *buf, int count);
int rtf_read_timed(int fd, void *buf, int count, int ms_delay);
int rtf_read_if(int fd, void *buf, int count);
int rtf_write_timed(int fd, void *buf, int count, int ms_delay);
int rtf_overwrite(int fd, void *buf, int count);
int rtf_write_if(int fd, void *buf, int count);
int rtf_sem_init(int fd, int value);
int rtf_sem_wait(int fd);
int rtf_sem_trywait(int fd);
int rtf_sem_timed_wait(int fd, int ms_delay);
int rtf_sem_post(int fd);
int rtf_sem_destroy(int fd);
int rtf_set_async_sig(int fd, int signum);
int rtf_getfifobyname(const char *name);
int rtf_named_create(const char *name, int size);
int rtf_create_named(const char *name);

/* The device name of FIFO `minor` (this one works: it only formats the name). */
static inline char *rtf_getfifobyminor(int minor, char *buf, int len)
{
	snprintf(buf, (size_t)len, CONFIG_RTAI_FIFOS_TEMPLATE, minor);
	return buf;
}

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_FIFOS_H */
