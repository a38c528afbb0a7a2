#include <immintrin.h>
#include <stdio.h>
#include <time.h>
static double now(){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+1e-9*t.tv_nsec;}
float grid[1<<16];
int main(){
  for(int i=0;i<(1<<16);i++) grid[i]=i*0.5f;
  long N=50000000L;
  __m512i idx[8];
  for(int j=0;j<8;j++) idx[j]=_mm512_setr_epi32(0+j*7,97,1003,5000,7,12000,33,800,4096,9,60000,123,4567,2222,31000,17);
  __m512 acc[8]; for(int j=0;j<8;j++) acc[j]=_mm512_setzero_ps();
  double t0=now();
  for(long i=0;i<N;i++){
    #pragma GCC unroll 8
    for(int j=0;j<8;j++){ acc[j]=_mm512_add_ps(acc[j],_mm512_i32gather_ps(idx[j],grid,4)); }
    __asm__ volatile("":"+v"(acc[0]),"+v"(acc[1]),"+v"(acc[2]),"+v"(acc[3]),"+v"(acc[4]),"+v"(acc[5]),"+v"(acc[6]),"+v"(acc[7]));
  }
  double t=now()-t0; float s[16]; _mm512_storeu_ps(s,acc[0]);
  printf("vgatherdps zmm (16 floats from a 256 KB table): %.2f cycles each at 3.66 GHz (%g)\n", t*3.66e9/(8.0*N), s[0]);
  return 0;}
