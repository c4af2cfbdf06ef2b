/*
 * pil_harness.c - processor in the loop: a compiled Navigation sketch runs
 * in libsimavr while the cfql simulator (Python, through ctypes) supplies
 * the sensor readings and moves the robot.
 *
 * One control step (pil_step()):
 *   1. the four readings become voltages on the ADC inputs the sketch
 *      reads (its pin map, below), chosen so that simavr's conversion
 *      returns exactly the reading;
 *   2. the MCU runs until the sketch ends its period: with CFQL_PIL the
 *      sketch's wait for the next 32 ms period is one write of 1 to
 *      GPIOR0, and nothing else differs from the robot's build;
 *   3. each wheel command is read back from the motor pins the sketch
 *      drives: the duty cycle from the Timer0 compare register when the
 *      pin is connected to the timer (analogWrite), else from the pin's
 *      PORT bit (analogWrite(pin, 0) makes the pin a plain low output); the
 *      sign from the two H-bridge direction pins where the board has them.
 * The cycles from the previous period's end to this one are the step's
 * cost on the MCU (the first step also holds reset and setup()).
 */
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "avr_adc.h"
#include "avr_eeprom.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_io.h"

/* Supply and ADC reference of the emulated board, millivolts. */
#define PIL_VCC_MV 5000u
/* The largest speed of the controller (CFQL_SPEED_LIMIT). */
#define PIL_SPEED_LIMIT 100

/* Data-space addresses (I/O address + 0x20) from the ATmega328P and
 * ATtiny85 datasheets, and the Navigation sketch's pin map on each. */
typedef struct {
    const char *name;
    uint16_t gpior0, ramstart, tccr0a;
    uint8_t adc_channel[4]; /* Sensor (ir l, ir r, light l, light r) -> ADC mux channel. */
    uint16_t ocr[2];        /* Motor (left, right) -> its OCR0x register. */
    uint8_t com_bit[2];     /* COM0x1 bit of that channel in TCCR0A. */
    uint16_t pwm_port[2];   /* PORT register and bit of the PWM pin. */
    uint8_t pwm_bit[2];
    int has_direction;      /* 1: two H-bridge direction pins per motor. */
    uint16_t dir_port[2][2];
    uint8_t dir_bit[2][2];
} pil_mcu_t;

static const pil_mcu_t MCUS[] = {
    /* Uno: A0..A3; left ENA = D5 (PD5, OC0B), right ENB = D6 (PD6, OC0A);
     * IN1, IN2 = D7 (PD7), D8 (PB0); IN3, IN4 = D9 (PB1), D10 (PB2). */
    {"atmega328p", 0x3E, 0x100, 0x44, {0, 1, 2, 3}, {0x48, 0x47}, {5, 7}, {0x2B, 0x2B}, {5, 6},
     1, {{0x2B, 0x25}, {0x25, 0x25}}, {{7, 0}, {1, 2}}},
    /* ATtiny85: A1 (PB2), A3 (PB3), A2 (PB4), A0 (PB5); left PB0 (OC0A),
     * right PB1 (OC0B); no direction pins. */
    {"attiny85", 0x31, 0x60, 0x4A, {1, 3, 2, 0}, {0x49, 0x48}, {7, 5}, {0x38, 0x38}, {0, 1},
     0, {{0, 0}, {0, 0}}, {{0, 0}, {0, 0}}},
};

typedef struct {
    avr_t *avr;
    const pil_mcu_t *mcu;
    int marked;                 /* GPIOR0 was written: the period ended. */
    avr_cycle_count_t last_end; /* avr->cycle at the previous period's end. */
    uint32_t heap_start;        /* First SRAM byte above .data and .bss. */
    uint32_t behaviour_addr;    /* SRAM address of nav_robot.behaviour. */
    int16_t speed_of_duty[256]; /* Inverse of the sketch's speed -> duty map, -1: none. */
    char error[200];
} pil_t;

static const uint8_t PAINT = 0xA5;

static void on_gpior0(avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param)
{
    pil_t *p = param;
    avr->data[addr] = v;
    p->marked = 1;
}

static void quiet_logger(avr_t *avr, const int level, const char *format, va_list ap)
{
    (void)avr;
    (void)level;
    (void)format;
    (void)ap;
}

/* The sketch's duty = 2 v + v / 2 (nav_speed_to_pwm()), inverted. */
static void build_inverse(pil_t *p)
{
    for (int d = 0; d < 256; ++d) {
        p->speed_of_duty[d] = -1;
    }
    for (int v = 0; v <= PIL_SPEED_LIMIT; ++v) {
        p->speed_of_duty[(v << 1) + (v >> 1)] = (int16_t)v;
    }
}

const char *pil_error(const pil_t *p)
{
    return p ? p->error : "out of memory";
}

void pil_close(pil_t *p)
{
    if (p != NULL) {
        if (p->avr != NULL) {
            avr_terminate(p->avr);
        }
        free(p);
    }
}

/* Loads the ELF for mmcu at freq Hz with the given EEPROM image; NULL only
 * when out of memory, otherwise check pil_error() (empty on success). */
pil_t *pil_open(const char *elf, const char *mmcu, uint32_t freq, const uint8_t *eeprom,
                uint32_t eeprom_len)
{
    pil_t *p = calloc(1, sizeof *p);
    if (p == NULL) {
        return NULL;
    }
    for (size_t i = 0; i < sizeof MCUS / sizeof MCUS[0]; ++i) {
        if (strcmp(mmcu, MCUS[i].name) == 0) {
            p->mcu = &MCUS[i];
        }
    }
    if (p->mcu == NULL) {
        snprintf(p->error, sizeof p->error, "no pin map for MCU %s", mmcu);
        return p;
    }
    avr_global_logger_set(quiet_logger);
    elf_firmware_t fw;
    memset(&fw, 0, sizeof fw);
    if (elf_read_firmware(elf, &fw) != 0) {
        snprintf(p->error, sizeof p->error, "%s: cannot read the ELF firmware", elf);
        return p;
    }
    /* The sketch keeps the active behaviour in the first byte of its global
     * nav_robot; data symbols sit at 0x800000 + SRAM address in an AVR ELF. */
    for (uint32_t i = 0; i < fw.symbolcount; ++i) {
        if (strcmp(fw.symbol[i]->symbol, "nav_robot") == 0 && fw.symbol[i]->addr >= 0x800000u) {
            p->behaviour_addr = fw.symbol[i]->addr - 0x800000u;
        }
    }
    if (p->behaviour_addr == 0) {
        snprintf(p->error, sizeof p->error, "%s: no nav_robot variable (not the Navigation sketch)",
                 elf);
        return p;
    }
    strncpy(fw.mmcu, mmcu, sizeof fw.mmcu - 1);
    fw.frequency = freq;
    p->avr = avr_make_mcu_by_name(mmcu);
    if (p->avr == NULL) {
        snprintf(p->error, sizeof p->error, "simavr has no %s core", mmcu);
        return p;
    }
    avr_t *avr = p->avr;
    avr_init(avr);
    avr->log = LOG_NONE;
    avr_load_firmware(avr, &fw);
    avr->frequency = freq;
    avr->vcc = avr->avcc = avr->aref = PIL_VCC_MV;
    if (eeprom_len > 0) {
        avr_eeprom_desc_t d = {(uint8_t *)eeprom, 0, eeprom_len};
        /* simavr 1.6 returns -1 even on success; -2 is its "invalid argument". */
        if (avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &d) == -2) {
            snprintf(p->error, sizeof p->error, "cannot write %u bytes of EEPROM", eeprom_len);
            return p;
        }
    }
    avr_register_io_write(avr, p->mcu->gpior0, on_gpior0, p);
    /* Paint the SRAM above .data and .bss: the lowest byte changed later is
     * the deepest the stack reached (a pushed byte equal to the paint is
     * missed, so the figure can only err low by a byte or so). */
    p->heap_start = p->mcu->ramstart + fw.datasize + fw.bsssize;
    for (uint32_t a = p->heap_start; a <= avr->ramend; ++a) {
        avr->data[a] = PAINT;
    }
    build_inverse(p);
    return p;
}

static int port_bit(const avr_t *avr, uint16_t port, uint8_t bit)
{
    return (avr->data[port] >> bit) & 1;
}

/* One wheel's signed speed from the pins the sketch drives, or -1000 when
 * the pins hold no command the sketch can produce. */
static int decode_wheel(const pil_t *p, int side)
{
    const pil_mcu_t *m = p->mcu;
    const avr_t *avr = p->avr;
    int duty;
    if ((avr->data[m->tccr0a] >> m->com_bit[side]) & 1) {
        duty = avr->data[m->ocr[side]];
    } else {
        duty = port_bit(avr, m->pwm_port[side], m->pwm_bit[side]) ? 255 : 0;
    }
    int speed = p->speed_of_duty[duty];
    if (speed < 0) {
        return -1000;
    }
    if (m->has_direction) {
        int fwd = port_bit(avr, m->dir_port[side][0], m->dir_bit[side][0]);
        int rev = port_bit(avr, m->dir_port[side][1], m->dir_bit[side][1]);
        if (fwd && rev) {
            return -1000;
        }
        if (rev) {
            return -speed;
        }
        if (!fwd && speed != 0) {
            return -1000;
        }
    }
    return speed;
}

/* One control period: sensors in; wheels, the active behaviour and cycles
 * out. Returns 0, or -1
 * (no period end within max_cycles), -2 (the MCU crashed or stopped), -3
 * (the motor pins hold no valid command); pil_error() says more. */
int pil_step(pil_t *p, const uint16_t sensors[4], int16_t wheels[2], uint8_t *behaviour,
             uint64_t *cycles, uint64_t max_cycles)
{
    avr_t *avr = p->avr;
    for (int i = 0; i < 4; ++i) {
        /* simavr converts floor(mV * 1023 / Vref); the smallest voltage whose
         * conversion is the reading is ceil(reading * Vref / 1023). */
        uint32_t mv = ((uint32_t)sensors[i] * PIL_VCC_MV + 1022u) / 1023u;
        avr_raise_irq(avr_io_getirq(avr, AVR_IOCTL_ADC_GETIRQ, p->mcu->adc_channel[i]), mv);
    }
    p->marked = 0;
    avr_cycle_count_t start = avr->cycle;
    while (!p->marked) {
        int state = avr_run(avr);
        if (state == cpu_Done || state == cpu_Crashed) {
            snprintf(p->error, sizeof p->error, "the MCU %s at cycle %llu",
                     state == cpu_Crashed ? "crashed" : "stopped",
                     (unsigned long long)avr->cycle);
            return -2;
        }
        if (avr->cycle - start > max_cycles) {
            snprintf(p->error, sizeof p->error,
                     "no end of period within %llu cycles (the sketch must be built with "
                     "CFQL_PIL)", (unsigned long long)max_cycles);
            return -1;
        }
    }
    *cycles = avr->cycle - p->last_end;
    *behaviour = avr->data[p->behaviour_addr];
    p->last_end = avr->cycle;
    for (int side = 0; side < 2; ++side) {
        int w = decode_wheel(p, side);
        if (w == -1000) {
            snprintf(p->error, sizeof p->error, "motor %s pins hold no valid command",
                     side ? "right" : "left");
            return -3;
        }
        wheels[side] = (int16_t)w;
    }
    return 0;
}

/* Deepest stack use so far, bytes (see the paint in pil_open()). */
long pil_stack_peak(const pil_t *p)
{
    const avr_t *avr = p->avr;
    uint32_t lowest = avr->ramend + 1u;
    for (uint32_t a = p->heap_start; a <= avr->ramend; ++a) {
        if (avr->data[a] != PAINT) {
            lowest = a;
            break;
        }
    }
    return (long)(avr->ramend + 1u - lowest);
}
