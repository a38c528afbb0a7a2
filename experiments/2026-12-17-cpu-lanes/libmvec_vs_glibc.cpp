#include <immintrin.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <stdint.h>
#include <stdlib.h>
extern "C" {
__m256 _ZGVdN8v_atanf(__m256);
__m256 _ZGVdN8v_sinf(__m256);
__m256 _ZGVdN8v_cosf(__m256);
__m256 _ZGVdN8v_logf(__m256);
__m128 _ZGVbN4v_atanf(__m128);
__m128 _ZGVbN4v_sinf(__m128);
}
static int64_t ord(float f){int32_t i; memcpy(&i,&f,4); return i<0? -(int64_t)(i&0x7fffffff): i;}
template<class V, class S> void check(const char* name, V v, S s, float lo, float hi, int n) {
  int64_t worst=0; long diff=0;
  alignas(32) float x[8], y[8];
  for (int i=0;i<n;i+=8){ for(int j=0;j<8;++j) x[j]=lo+(hi-lo)*((i+j)/(float)n);
    __m256 r=v(_mm256_load_ps(x)); _mm256_store_ps(y,r);
    for(int j=0;j<8;++j){ float e=s(x[j]); int64_t d=llabs(ord(e)-ord(y[j])); if(d>worst)worst=d; diff+=d!=0; } }
  printf("%s: max %lld ulp vs glibc scalar, %.1f %% of %d inputs differ\n", name,(long long)worst, 100.0*diff/n, n);
}
int main(int argc, char**){
  const int n = 1<<22;
  check("atanf [-20,20]", _ZGVdN8v_atanf, atanf, -20, 20, n);
  check("sinf [-10,10]", _ZGVdN8v_sinf, sinf, -10, 10, n);
  check("cosf [-10,10]", _ZGVdN8v_cosf, cosf, -10, 10, n);
  check("logf (0,1]", _ZGVdN8v_logf, logf, 1e-7f, 1, n);
  if (argc > 1) return 0;
}
