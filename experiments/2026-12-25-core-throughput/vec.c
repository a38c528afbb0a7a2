#include <immintrin.h>
#include <stdio.h>
#include <time.h>
static double now(){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+1e-9*t.tv_nsec;}
#define N 200000000L
#define GHZ 3.66
// 12 independent accumulators so latency never limits
#define BODY(OP) \
  for (long i=0;i<N;i++){ a0=OP(a0,b);a1=OP(a1,b);a2=OP(a2,b);a3=OP(a3,b);a4=OP(a4,b);a5=OP(a5,b);a6=OP(a6,b);a7=OP(a7,b);a8=OP(a8,b);a9=OP(a9,b);a10=OP(a10,b);a11=OP(a11,b); __asm__ volatile("":"+v"(a0),"+v"(a1),"+v"(a2),"+v"(a3),"+v"(a4),"+v"(a5),"+v"(a6),"+v"(a7),"+v"(a8),"+v"(a9),"+v"(a10),"+v"(a11));}
#define RUN(NAME,OP) { __m512 a0=_mm512_set1_ps(1),a1=a0,a2=a0,a3=a0,a4=a0,a5=a0,a6=a0,a7=a0,a8=a0,a9=a0,a10=a0,a11=a0; __m512 b=_mm512_set1_ps(1.0000001f); double t0=now(); BODY(OP) double t=now()-t0; float s[16]; _mm512_storeu_ps(s,_mm512_add_ps(a0,a11)); printf("%-10s %.2f per cycle at %.2f GHz (%.3f ns per op) %g\n",NAME,12.0*N/t/1e9/GHZ,GHZ,t/(12.0*N)*1e9,s[0]); }
#define ADD(x,y) _mm512_add_ps(x,y)
#define MUL(x,y) _mm512_mul_ps(x,y)
#define DIV(x,y) _mm512_div_ps(x,y)
#define SQRT(x,y) _mm512_sqrt_ps(x)
#define MULU(x,y) _mm512_castsi512_ps(_mm512_mul_epu32(_mm512_castps_si512(x),_mm512_castps_si512(y)))
#define XOR(x,y) _mm512_castsi512_ps(_mm512_xor_si512(_mm512_castps_si512(x),_mm512_castps_si512(y)))
#define SHUF(x,y) _mm512_castsi512_ps(_mm512_shuffle_epi32(_mm512_castps_si512(x),0xB1))
int main(){
 RUN("vaddps",ADD) RUN("vmulps",MUL) RUN("vdivps",DIV) RUN("vsqrtps",SQRT) RUN("vpmuludq",MULU) RUN("vpxord",XOR) RUN("vpshufd",SHUF)
 // mixed add+mul
 { __m512 a0=_mm512_set1_ps(1),a1=a0,a2=a0,a3=a0,a4=a0,a5=a0,a6=a0,a7=a0; __m512 b=_mm512_set1_ps(1.0000001f); double t0=now();
   for(long i=0;i<N;i++){a0=ADD(a0,b);a1=MUL(a1,b);a2=ADD(a2,b);a3=MUL(a3,b);a4=ADD(a4,b);a5=MUL(a5,b);a6=ADD(a6,b);a7=MUL(a7,b); __asm__ volatile("":"+v"(a0),"+v"(a1),"+v"(a2),"+v"(a3),"+v"(a4),"+v"(a5),"+v"(a6),"+v"(a7));}
   double t=now()-t0; printf("add+mul, 4 + 4 chains (latency-bound: see mix.c) %.2f per cycle\n",8.0*N/t/1e9/GHZ); }
 return 0;}
