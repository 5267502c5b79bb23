# 125 still poses of 290 s at 200 Hz joined by 2 s turns (10.1 h), a magnetometer with hard iron
# (1200,-800,400) nT and 200 nT noise in a 50,000 nT field; t_s,x,y,z.
function gauss() { return sqrt(-2*log(1-rand()))*cos(6.283185307*rand()) }
BEGIN {
  srand(7); print "t_s,x,y,z"; t = 0; n = 125
  for (p = 0; p < n; p++) {
    z = 1 - 2*(p + 0.5)/n; r = sqrt(1 - z*z); a = p * 2.399963
    dx[p] = r*cos(a); dy[p] = r*sin(a); dz[p] = z
  }
  for (p = 0; p < n; p++) {
    for (i = 0; i < 58000; i++) {
      printf "%.3f,%.1f,%.1f,%.1f\n", t, 50000*dx[p]+1200+200*gauss(), 50000*dy[p]-800+200*gauss(), 50000*dz[p]+400+200*gauss(); t += 0.005
    }
    if (p + 1 < n) for (i = 0; i < 400; i++) {
      f = i/400; x = dx[p]*(1-f)+dx[p+1]*f; y = dy[p]*(1-f)+dy[p+1]*f; w = dz[p]*(1-f)+dz[p+1]*f; m = sqrt(x*x+y*y+w*w)
      printf "%.3f,%.1f,%.1f,%.1f\n", t, 50000*x/m+1200+200*gauss(), 50000*y/m-800+200*gauss(), 50000*w/m+400+200*gauss(); t += 0.005
    }
  }
}
