#include <immintrin.h>
#include <stdio.h>
#include <time.h>
static double now(){struct timespec t;clock_gettime(CLOCK_MONOTONIC,&t);return t.tv_sec+1e-9*t.tv_nsec;}
int main(){ long N=100000000L; double t0,t;
{
__m512 a0=_mm512_set1_ps(1.0f);__m512 a1=_mm512_set1_ps(2.0f);__m512 a2=_mm512_set1_ps(3.0f);__m512 a3=_mm512_set1_ps(4.0f);__m512 a4=_mm512_set1_ps(5.0f);__m512 a5=_mm512_set1_ps(6.0f);__m512 m0=_mm512_set1_ps(7.0f);__m512 m1=_mm512_set1_ps(8.0f);__m512 m2=_mm512_set1_ps(9.0f);__m512 m3=_mm512_set1_ps(10.0f);__m512 m4=_mm512_set1_ps(11.0f);__m512 m5=_mm512_set1_ps(12.0f);__m512 m6=_mm512_set1_ps(13.0f);__m512 m7=_mm512_set1_ps(14.0f);
__m512 b=_mm512_set1_ps(1.0000001f); t0=now(); for(long i=0;i<N;i++){ __asm__ volatile("vaddps %[b],%[a0],%[a0]\n"
"vmulps %[b],%[m0],%[m0]\n"
"vaddps %[b],%[a1],%[a1]\n"
"vmulps %[b],%[m1],%[m1]\n"
"vaddps %[b],%[a2],%[a2]\n"
"vmulps %[b],%[m2],%[m2]\n"
"vaddps %[b],%[a3],%[a3]\n"
"vmulps %[b],%[m3],%[m3]\n"
"vaddps %[b],%[a4],%[a4]\n"
"vmulps %[b],%[m4],%[m4]\n"
"vaddps %[b],%[a5],%[a5]\n"
"vmulps %[b],%[m5],%[m5]\n"
"vmulps %[b],%[m6],%[m6]\n"
"vmulps %[b],%[m7],%[m7]\n" : [a0]"+v"(a0),[a1]"+v"(a1),[a2]"+v"(a2),[a3]"+v"(a3),[a4]"+v"(a4),[a5]"+v"(a5),[m0]"+v"(m0),[m1]"+v"(m1),[m2]"+v"(m2),[m3]"+v"(m3),[m4]"+v"(m4),[m5]"+v"(m5),[m6]"+v"(m6),[m7]"+v"(m7) : [b]"v"(b)); } t=now()-t0;
printf("zmm add+mul mixed: %.2f per ns = %.2f per cycle at 3.66 GHz\n", 14.0*N/t/1e9, 14.0*N/t/1e9/3.66); }
{
__m256 a0=_mm256_set1_ps(1.0f);__m256 a1=_mm256_set1_ps(2.0f);__m256 a2=_mm256_set1_ps(3.0f);__m256 a3=_mm256_set1_ps(4.0f);__m256 a4=_mm256_set1_ps(5.0f);__m256 a5=_mm256_set1_ps(6.0f);__m256 m0=_mm256_set1_ps(7.0f);__m256 m1=_mm256_set1_ps(8.0f);__m256 m2=_mm256_set1_ps(9.0f);__m256 m3=_mm256_set1_ps(10.0f);__m256 m4=_mm256_set1_ps(11.0f);__m256 m5=_mm256_set1_ps(12.0f);__m256 m6=_mm256_set1_ps(13.0f);__m256 m7=_mm256_set1_ps(14.0f);
__m256 b=_mm256_set1_ps(1.0000001f); t0=now(); for(long i=0;i<N;i++){ __asm__ volatile("vaddps %[b],%[a0],%[a0]\n"
"vmulps %[b],%[m0],%[m0]\n"
"vaddps %[b],%[a1],%[a1]\n"
"vmulps %[b],%[m1],%[m1]\n"
"vaddps %[b],%[a2],%[a2]\n"
"vmulps %[b],%[m2],%[m2]\n"
"vaddps %[b],%[a3],%[a3]\n"
"vmulps %[b],%[m3],%[m3]\n"
"vaddps %[b],%[a4],%[a4]\n"
"vmulps %[b],%[m4],%[m4]\n"
"vaddps %[b],%[a5],%[a5]\n"
"vmulps %[b],%[m5],%[m5]\n"
"vmulps %[b],%[m6],%[m6]\n"
"vmulps %[b],%[m7],%[m7]\n" : [a0]"+v"(a0),[a1]"+v"(a1),[a2]"+v"(a2),[a3]"+v"(a3),[a4]"+v"(a4),[a5]"+v"(a5),[m0]"+v"(m0),[m1]"+v"(m1),[m2]"+v"(m2),[m3]"+v"(m3),[m4]"+v"(m4),[m5]"+v"(m5),[m6]"+v"(m6),[m7]"+v"(m7) : [b]"v"(b)); } t=now()-t0;
printf("ymm add+mul mixed: %.2f per ns = %.2f per cycle at 3.66 GHz\n", 14.0*N/t/1e9, 14.0*N/t/1e9/3.66); }
return 0;}