#include <immintrin.h>
#include <math.h>
extern "C" __m256 _ZGVdN8v_atanf(__m256);
extern "C" __m256 _ZGVdN8v_sinf(__m256);
volatile float sink; 
int main(int argc, char** argv){
  float acc=0; __m256 va=_mm256_setzero_ps();
  if (argc>1) { for(int i=0;i<100000;++i){ __m256 x=_mm256_set1_ps(i*1e-4f); va=_mm256_add_ps(va,_ZGVdN8v_atanf(x)); va=_mm256_add_ps(va,_ZGVdN8v_sinf(x)); } float t[8]; _mm256_storeu_ps(t,va); sink=t[0]; }
  else { for(int i=0;i<800000;++i){ float x=(i/8)*1e-4f; acc+=atanf(x); acc+=sinf(x);} sink=acc; }
}
