/* ARM semihosting (bkpt 0xab): the test's console and exit code under QEMU
 * (-semihosting-config enable=on,target=native). */
#ifndef OSAMPC_TEST_EMBEDDED_SEMIHOSTING_H
#define OSAMPC_TEST_EMBEDDED_SEMIHOSTING_H

void semihost_write(const char *s);                     /* SYS_WRITE0 */
void semihost_write_uint(unsigned long x);              /* decimal */
__attribute__((noreturn)) void semihost_exit(int code); /* SYS_EXIT: 0 -> QEMU exits 0, else 1 */

#endif
