# Makes a 32-lane variant of a generated 16-lane fused kernel source (experiment, not product):
# the lane width 32 (GCC vector_size(128), which clang splits into two zmm registers per value),
# the AVX-512 intrinsic paths replaced by per-half intrinsics.
import sys
s=open(sys.argv[1]).read()
a='#if defined(__AVX512F__)\nconstexpr int kLanes = 16;'
assert a in s
s=s.replace(a,'#if 1\nconstexpr int kLanes = 32;',1)
s=s.replace('#if defined(__AVX512F__)','#if 0').replace('#elif defined(__AVX2__)','#elif 0')
H='''struct P2f { __m512 a, b; };
struct P2i { __m512i a, b; };
'''
s=s.replace('typedef int LaneVi __attribute__((vector_size(4 * kLanes)));','typedef int LaneVi __attribute__((vector_size(4 * kLanes)));\n'+H,1)
old_g='''  LaneVf r;
  for (int l = 0; l < kLanes; ++l) r[l] = p[i.v[l]];
  return LaneF(r);
#endif
}'''
assert old_g in s
s=s.replace(old_g,'''  P2i ii; __builtin_memcpy(&ii, &i.v, 128);
  P2f r{_mm512_i32gather_ps(ii.a, p, 4), _mm512_i32gather_ps(ii.b, p, 4)};
  LaneVf o; __builtin_memcpy(&o, &r, 128); return LaneF(o);
#endif
}''')
def un(name, e):
    global s
    old='''  LaneVf r;
  for (int l = 0; l < kLanes; ++l) r[l] = __builtin_%s(x.v[l]);
  return LaneF(r);'''%name
    assert old in s, name
    s=s.replace(old,'''  P2f xx; __builtin_memcpy(&xx, &x.v, 128);
  P2f r{%s, %s};
  LaneVf o; __builtin_memcpy(&o, &r, 128); return LaneF(o);'''%(e%'xx.a', e%'xx.b'))
un('sqrtf','_mm512_sqrt_ps(%s)')
un('floorf','_mm512_roundscale_ps(%s, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC)')
un('rintf','_mm512_roundscale_ps(%s, _MM_FROUND_CUR_DIRECTION)')
old_m='''  const LaneVu64 p = __builtin_convertvector(b, LaneVu64) * static_cast<unsigned long long>(a);
  hi = __builtin_convertvector(p >> 32, LaneVu);'''
assert old_m in s
s=s.replace(old_m,'''  P2i bb2; __builtin_memcpy(&bb2, &b, 128);
  const __m512i aa = _mm512_set1_epi32(static_cast<int>(a));
  P2i h;
  {const __m512i even = _mm512_mul_epu32(bb2.a, aa); const __m512i odd = _mm512_mul_epu32(_mm512_srli_epi64(bb2.a, 32), aa);
   h.a = _mm512_mask_blend_epi32(0xAAAA, _mm512_srli_epi64(even, 32), odd);}
  {const __m512i even = _mm512_mul_epu32(bb2.b, aa); const __m512i odd = _mm512_mul_epu32(_mm512_srli_epi64(bb2.b, 32), aa);
   h.b = _mm512_mask_blend_epi32(0xAAAA, _mm512_srli_epi64(even, 32), odd);}
  __builtin_memcpy(&hi, &h, 128);''')
open(sys.argv[2],'w').write(s)
