/* The machine's own 1 kHz floor, without Python or DDS (bench/bench_realtime.py compiles
   and runs it when a C compiler is there).

     rt_probe timer TICKS BUDGET_US   a paced loop: clock_nanosleep to each absolute 1 ms
                                      deadline, nothing else
     rt_probe pipe  TICKS BUDGET_US   the same loop exchanging one byte per tick with a second
                                      process over two pipes (it answers at once): the
                                      answer to tick k must be in at deadline k+1

   The pacing is the plant's (tslip_vp.ros.realtime.Pacer): a wake-up more than one period
   after its deadline is an overrun and the schedule restarts from it. Timer slack is 1 us
   (the plant's precise_sleep). "late": timer: a wake-up more than BUDGET_US later than the
   next one, and not an overrun (the answer window the timer alone takes from a tick; after
   an overrun the schedule restarts, so the next tick has its whole period); pipe: the
   answer not in at the next deadline. Prints one JSON line; wake-up lateness in seconds. */
#define _GNU_SOURCE
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define PERIOD 1000000LL          /* ns */
#define NBINS 200001              /* 1 us bins up to 200 ms */
static long hist[NBINS];

static long long now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1000000000LL + t.tv_nsec;
}

static void sleep_until(long long d) {
    struct timespec t = {d / 1000000000LL, d % 1000000000LL};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL))
        ;
}

static double quantile(long n, double q) {
    long rank = (long)(q * n + 0.999999), seen = 0;
    if (rank < 1) rank = 1;
    for (long i = 0; i < NBINS; i++)
        if ((seen += hist[i]) >= rank) return (i + 1) * 1e-6;
    return NBINS * 1e-6;
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: rt_probe timer|pipe TICKS BUDGET_US\n");
        return 2;
    }
    int pipe_mode = !strcmp(argv[1], "pipe");
    long n = atol(argv[2]);
    long long budget = atoll(argv[3]) * 1000LL;
    int a[2], b[2];
    pid_t child = -1;
    prctl(PR_SET_TIMERSLACK, 1000, 0, 0, 0);
    if (pipe_mode) {
        if (pipe(a) || pipe(b)) return 1;
        child = fork();
        if (child == 0) {         /* the answering side */
            char x;
            close(a[1]);
            close(b[0]);
            while (read(a[0], &x, 1) == 1)
                if (write(b[1], &x, 1) != 1) return 1;
            return 0;
        }
        close(a[0]);
        close(b[1]);
    }
    long late = 0, overruns = 0;
    long long overrun_max = 0, max_late = 0, prev = 0;
    char x = 1;
    long long deadline = now_ns() + PERIOD;
    if (pipe_mode && write(a[1], &x, 1) != 1) return 1;
    for (long k = 0; k < n; k++) {
        sleep_until(deadline);
        long long t = now_ns(), w = t - deadline;
        long us = (long)(w / 1000);
        hist[us < 0 ? 0 : us >= NBINS ? NBINS - 1 : us]++;
        if (w > max_late) max_late = w;
        if (pipe_mode) {
            struct pollfd p = {b[0], POLLIN, 0};
            int got = 0;
            while (poll(&p, 1, 0) == 1 && read(b[0], &x, 1) == 1) got = 1;
            if (!got) late++;
            if (write(a[1], &x, 1) != 1) return 1;
        } else if (k > 0 && prev <= PERIOD && prev - w > budget) {
            late++;
        }
        prev = w;
        if (w > PERIOD) {
            overruns++;
            if (w > overrun_max) overrun_max = w;
            deadline = t + PERIOD;
        } else {
            deadline += PERIOD;
        }
    }
    if (pipe_mode) {
        close(a[1]);
        waitpid(child, NULL, 0);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double cpu = ru.ru_utime.tv_sec + ru.ru_stime.tv_sec + 1e-6 * (ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    printf("{\"ticks\": %ld, \"late\": %ld, \"missing\": %ld, \"overruns\": %ld, "
           "\"overrun_max\": %.9f, \"p50\": %.6f, \"p99\": %.6f, \"max\": %.9f, \"cpu\": %.6f}\n",
           n, late, late, overruns, overrun_max * 1e-9, quantile(n, 0.5), quantile(n, 0.99),
           max_late * 1e-9, cpu);
    return 0;
}
