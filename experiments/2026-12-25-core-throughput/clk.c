#include <stdio.h>
#include <time.h>
static double now(){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+1e-9*t.tv_nsec;}
int main(){
  unsigned long n=2000000000UL, x=1;
  for(int rep=0;rep<3;rep++){
  double t0=now();
  for(unsigned long i=0;i<n;i++){ __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0":"+r"(x)); }
  double t=now()-t0;
  printf("dependent adds: %.3f GHz (1-cycle latency each)\n", 4.0*n/t/1e9);
  }
  return x == 0;  // 0: x is never 0 (keeps the loop)
}
