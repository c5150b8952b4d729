/* rtai_comedi.h — RTAI's kernel comedi interface (kcomedi): not supported by reflex's user-space
 * RTAI (it drives comedi's kernel drivers from RTAI kernel tasks). Declared so that programs build;
 * every call returns -ENOSYS (NULL / 0 where RTAI returns a handle or a value) and says so once on
 * stderr. From user space use comedilib (libcomedi-dev), whose calls a reflex task may make. */
#ifndef _RTAI_COMEDI_H
#define _RTAI_COMEDI_H

#include <rtai_lxrt.h>

typedef unsigned int lsampl_t;
typedef unsigned short sampl_t;
typedef struct comedi_cmd_struct comedi_cmd;
typedef struct comedi_insn_struct comedi_insn;
typedef struct comedi_insnlist_struct comedi_insnlist;
typedef struct comedi_trig_struct comedi_trig;

#ifdef __cplusplus
extern "C" {
#endif

void *comedi_open(const char *filename);
int comedi_close(void *dev);
int comedi_lock(void *dev, unsigned int subdev);
int comedi_unlock(void *dev, unsigned int subdev);
int comedi_cancel(void *dev, unsigned int subdev);
int comedi_register_callback(void *dev, unsigned int subdev, unsigned int mask, int (*cb)(unsigned int, void *),
                             void *arg);
int comedi_command(void *dev, comedi_cmd *cmd);
int comedi_command_test(void *dev, comedi_cmd *cmd);
int comedi_trigger(void *dev, unsigned int subdev, comedi_trig *it);
int comedi_data_write(void *dev, unsigned int subdev, unsigned int chan, unsigned int range, unsigned int aref,
                      lsampl_t data);
int comedi_data_read(void *dev, unsigned int subdev, unsigned int chan, unsigned int range, unsigned int aref,
                     lsampl_t *data);
int comedi_data_read_delayed(void *dev, unsigned int subdev, unsigned int chan, unsigned int range,
                             unsigned int aref, lsampl_t *data, unsigned int nanosec);
int comedi_data_read_hint(void *dev, unsigned int subdev, unsigned int chan, unsigned int range, unsigned int aref);
int comedi_dio_config(void *dev, unsigned int subdev, unsigned int chan, unsigned int io);
int comedi_dio_read(void *dev, unsigned int subdev, unsigned int chan, unsigned int *val);
int comedi_dio_write(void *dev, unsigned int subdev, unsigned int chan, unsigned int val);
int comedi_dio_bitfield(void *dev, unsigned int subdev, unsigned int mask, unsigned int *bits);
int comedi_get_n_subdevices(void *dev);
int comedi_get_version_code(void *dev);
int comedi_get_subdevice_type(void *dev, unsigned int subdevice);
int comedi_find_subdevice_by_type(void *dev, int type, unsigned int subd);
int comedi_get_n_channels(void *dev, unsigned int subdevice);
lsampl_t comedi_get_maxdata(void *dev, unsigned int subdevice, unsigned int chan);
int comedi_get_n_ranges(void *dev, unsigned int subdevice, unsigned int chan);
int comedi_do_insn(void *dev, comedi_insn *insn);
int comedi_do_insnlist(void *dev, comedi_insnlist *il);
int comedi_poll(void *dev, unsigned int subdev);
long rt_comedi_wait(unsigned int *cbmask);
long rt_comedi_wait_if(unsigned int *cbmask);
long rt_comedi_wait_until(RTIME until, unsigned int *cbmask);
long rt_comedi_wait_timed(RTIME delay, unsigned int *cbmask);

#ifdef __cplusplus
}
#endif

#endif /* !_RTAI_COMEDI_H */
