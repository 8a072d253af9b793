/* ats_emulated_unit.c — an accelerometer unit's coefficient service, emulated on a pty.
 *
 * Usage: ats_emulated_unit --serial SN
 * Creates a pseudo-terminal (openpty, raw mode), prints its slave path (e.g. /dev/pts/7)
 * on one stdout line when ready, then serves the line-based ASCII service protocol of
 * docs/coefficients.md ("Serial service protocol") until killed:
 *
 *   ID?                  -> OK <serial>
 *   LOAD <len>           -> OK READY <len>, then one line of 2*len hex digits
 *                           -> OK LOADED <len> <crc32 hex> | ERR <NAME> <reason>
 *   CRC?                 -> OK <crc32 hex>              | ERR NO_COEFFS ...
 *   READ                 -> OK <len> <hex>              | ERR NO_COEFFS ...
 *   COMP <output> <temp_c> -> OK <accel_g> <flags> <temp_used_c> | ERR <NAME> <reason>
 *   STEP <time_s> <output> <temp_c>
 *                        -> OK <accel_g> <flags> <temp_used_c> <rate_c_per_min> <branch>
 *                           (time-series compensation with the unit's state: lag, hysteresis)
 *   RESET                -> OK RESET   (forget the time series: as at power-on)
 *   ERASE                -> OK ERASED
 *
 * Every blob is checked by the C reference (ats_coeff_parse, with this unit's serial) before
 * it replaces the stored one, so a rejected LOAD leaves the previous coefficients in place.
 * Compensation is ats_coeff_compensate() / ats_coeff_compensate_step() exactly as firmware
 * would run it; a successful LOAD, ERASE and RESET start a new time series (state re-initialised). */
#include "ats_coeff.h"

#include <errno.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#define LINE_MAX_BYTES (2u * ATS_COEFF_MAX_BLOB_BYTES + 64u)

typedef struct unit {
  int fd;
  char serial[ATS_COEFF_SERIAL_BYTES];
  uint8_t blob[ATS_COEFF_MAX_BLOB_BYTES];
  size_t blob_len;     /* 0: no coefficients loaded */
  ats_coeff_set set;   /* parsed from blob when blob_len > 0 */
  ats_comp_state state; /* time series of STEP */
  size_t pending_load; /* > 0: next line is the hex payload of this many bytes */
} unit;

static void reply(const unit* u, const char* text) {
  size_t len = strlen(text);
  size_t done = 0;
  while (done < len) {
    ssize_t n = write(u->fd, text + done, len - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return;
    }
    done += (size_t)n;
  }
  (void)!write(u->fd, "\n", 1);
}

static void reply_status(const unit* u, ats_coeff_status st) {
  char line[256];
  snprintf(line, sizeof line, "ERR %s %s", ats_coeff_status_name(st), ats_coeff_strerror(st));
  reply(u, line);
}

static int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

static void handle_payload(unit* u, const char* line) {
  uint8_t buf[ATS_COEFF_MAX_BLOB_BYTES];
  size_t len = u->pending_load, i;
  ats_coeff_set parsed;
  ats_coeff_status st;
  char out[128];
  u->pending_load = 0;
  if (strlen(line) != 2u * len) {
    snprintf(out, sizeof out, "ERR BAD_HEX expected %lu hex digits, got %lu",
             (unsigned long)(2u * len), (unsigned long)strlen(line));
    reply(u, out);
    return;
  }
  for (i = 0; i < len; ++i) {
    int hi = hex_value(line[2 * i]), lo = hex_value(line[2 * i + 1]);
    if (hi < 0 || lo < 0) {
      snprintf(out, sizeof out, "ERR BAD_HEX non-hex digit at payload byte %lu", (unsigned long)i);
      reply(u, out);
      return;
    }
    buf[i] = (uint8_t)(hi * 16 + lo);
  }
  st = ats_coeff_parse(buf, len, u->serial, &parsed);
  if (st != ATS_COEFF_OK) {
    reply_status(u, st);
    return;
  }
  memcpy(u->blob, buf, len);
  u->blob_len = len;
  u->set = parsed;
  ats_comp_state_init(&u->state);
  snprintf(out, sizeof out, "OK LOADED %lu %08lX", (unsigned long)len, (unsigned long)parsed.crc32);
  reply(u, out);
}

static void handle_command(unit* u, char* line) {
  char out[LINE_MAX_BYTES];
  if (strcmp(line, "ID?") == 0) {
    snprintf(out, sizeof out, "OK %s", u->serial);
    reply(u, out);
  } else if (strncmp(line, "LOAD ", 5) == 0) {
    char* end = NULL;
    unsigned long len = strtoul(line + 5, &end, 10);
    if (end == line + 5 || *end != '\0' || len < ATS_COEFF_MIN_BLOB_BYTES ||
        len > ATS_COEFF_MAX_BLOB_BYTES) {
      snprintf(out, sizeof out, "ERR BAD_LENGTH LOAD expects a length in %u..%u bytes",
               (unsigned)ATS_COEFF_MIN_BLOB_BYTES, (unsigned)ATS_COEFF_MAX_BLOB_BYTES);
      reply(u, out);
      return;
    }
    u->pending_load = (size_t)len;
    snprintf(out, sizeof out, "OK READY %lu", len);
    reply(u, out);
  } else if (strcmp(line, "CRC?") == 0 || strcmp(line, "READ") == 0) {
    if (u->blob_len == 0) {
      reply(u, "ERR NO_COEFFS no coefficients loaded");
    } else if (line[0] == 'C') {
      snprintf(out, sizeof out, "OK %08lX", (unsigned long)u->set.crc32);
      reply(u, out);
    } else {
      size_t i, n = (size_t)snprintf(out, sizeof out, "OK %lu ", (unsigned long)u->blob_len);
      for (i = 0; i < u->blob_len; ++i) n += (size_t)snprintf(out + n, 3, "%02X", u->blob[i]);
      reply(u, out);
    }
  } else if (strncmp(line, "COMP ", 5) == 0) {
    char *p = line + 5, *e1 = NULL, *e2 = NULL;
    double output = strtod(p, &e1), temp_c = 0.0;
    ats_comp_result r;
    ats_coeff_status st;
    if (e1 != p) temp_c = strtod(e1, &e2);
    if (e1 == p || e2 == e1 || *e2 != '\0') {
      reply(u, "ERR BAD_ARGS COMP expects <output> <temp_c> as two numbers");
      return;
    }
    if (u->blob_len == 0) {
      reply(u, "ERR NO_COEFFS no coefficients loaded");
      return;
    }
    st = ats_coeff_compensate(&u->set, output, temp_c, &r);
    if (st != ATS_COEFF_OK) {
      reply_status(u, st);
      return;
    }
    snprintf(out, sizeof out, "OK %.17g %u %.17g", r.accel_g, r.flags, r.temp_used_c);
    reply(u, out);
  } else if (strncmp(line, "STEP ", 5) == 0) {
    double v[3];
    char *p = line + 5, *end = NULL;
    int i;
    ats_comp_result r;
    ats_coeff_status st;
    for (i = 0; i < 3; ++i, p = end) {
      v[i] = strtod(p, &end);
      if (end == p) break;
    }
    if (i < 3 || *end != '\0') {
      reply(u, "ERR BAD_ARGS STEP expects <time_s> <output> <temp_c> as three numbers");
      return;
    }
    if (u->blob_len == 0) {
      reply(u, "ERR NO_COEFFS no coefficients loaded");
      return;
    }
    st = ats_coeff_compensate_step(&u->set, &u->state, v[0], v[1], v[2], &r);
    if (st != ATS_COEFF_OK) {
      reply_status(u, st);
      return;
    }
    snprintf(out, sizeof out, "OK %.17g %u %.17g %.17g %d", r.accel_g, r.flags, r.temp_used_c,
             r.rate_c_per_min, r.branch);
    reply(u, out);
  } else if (strcmp(line, "RESET") == 0) {
    ats_comp_state_init(&u->state);
    reply(u, "OK RESET");
  } else if (strcmp(line, "ERASE") == 0) {
    u->blob_len = 0;
    memset(&u->set, 0, sizeof u->set);
    ats_comp_state_init(&u->state);
    reply(u, "OK ERASED");
  } else {
    snprintf(out, sizeof out,
             "ERR UNKNOWN_COMMAND expected ID?, LOAD, CRC?, READ, COMP, STEP, RESET or ERASE");
    reply(u, out);
  }
}

static void handle_line(unit* u, char* line) {
  size_t n = strlen(line);
  if (n > 0 && line[n - 1] == '\r') line[--n] = '\0';
  if (u->pending_load > 0) {
    handle_payload(u, line);
  } else if (n > 0) {
    handle_command(u, line);
  }
}

static int usage(const char* argv0) {
  fprintf(stderr, "usage: %s --serial SN   (serial: 1..%u printable ASCII characters)\n", argv0,
          (unsigned)(ATS_COEFF_SERIAL_BYTES - 1u));
  return 2;
}

int main(int argc, char** argv) {
  static unit u;
  static char line[LINE_MAX_BYTES + 1];
  size_t line_len = 0;
  int overflow = 0, slave = -1;
  char name[256];
  struct termios tio;

  if (argc != 3 || strcmp(argv[1], "--serial") != 0 || argv[2][0] == '\0' ||
      strlen(argv[2]) >= ATS_COEFF_SERIAL_BYTES) {
    return usage(argv[0]);
  }
  strcpy(u.serial, argv[2]);

  memset(&tio, 0, sizeof tio);
  cfmakeraw(&tio);
  if (openpty(&u.fd, &slave, name, &tio, NULL) != 0) {
    fprintf(stderr, "ats_emulated_unit: openpty failed: %s\n", strerror(errno));
    return 3;
  }
  /* Keep our slave fd open: the master then never sees EOF/EIO when a client closes. */
  printf("%s\n", name);
  fflush(stdout);

  for (;;) {
    char chunk[512];
    ssize_t n = read(u.fd, chunk, sizeof chunk);
    ssize_t i;
    if (n < 0) {
      if (errno == EINTR) continue;
      fprintf(stderr, "ats_emulated_unit: read failed: %s\n", strerror(errno));
      return 3;
    }
    for (i = 0; i < n; ++i) {
      if (chunk[i] == '\n') {
        line[line_len] = '\0';
        if (overflow) {
          u.pending_load = 0;
          reply(&u, "ERR LINE_TOO_LONG line longer than the longest valid command");
        } else {
          handle_line(&u, line);
        }
        line_len = 0;
        overflow = 0;
      } else if (line_len < LINE_MAX_BYTES) {
        line[line_len++] = chunk[i];
      } else {
        overflow = 1;
      }
    }
  }
}
