// The instrument panel page served by `tnav panel` (docs/panel.md): one self-contained document (no external
// scripts, fonts or map tiles: the machines are offline). Every shown value is an element with an id whose
// text is the formatted value and whose data-value is the number as received (tests read both).
#include "host_sim/tools/panel_server.hpp"

namespace tn::host::tools::panel {

const char* const kPanelPage = R"PANEL(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>tetranav panel</title>
<style>
body{margin:0;background:#111;color:#ddd;font:13px/1.3 monospace}
header{display:flex;gap:18px;align-items:center;padding:6px 10px;background:#222}
header b{color:#fff;font-size:15px}
#feed{padding:2px 8px;border-radius:3px;background:#555}
#feed[data-state=live]{background:#2a6}#feed[data-state=ended]{background:#468}
#feed[data-state=lost],#feed[data-state=disconnected]{background:#a33}
main{display:grid;grid-template-columns:80px 260px 80px 60px 110px 296px;grid-template-rows:262px auto;gap:8px;padding:8px}
canvas{background:#000;border:1px solid #333}
.box{border:1px solid #333;padding:6px}
.box h3{margin:0 0 4px;font-size:12px;color:#8cf}
table{border-collapse:collapse}td{padding:0 8px 0 0;white-space:nowrap}td.k{color:#999}
#status{grid-column:1/6;grid-row:2}#track-box{grid-column:6;grid-row:1/3}
#wind-box{grid-column:5;grid-row:1;padding:4px}#wind-box td{padding:0 4px 0 0}#wind-box p{margin:2px 0;color:#999;font-size:10px}
</style></head><body>
<header><b>tetranav</b><span id="feed" data-state="connecting">connecting</span>
<span>t <span id="t_s" data-value="">--</span> s</span><span>source <span id="source">--</span></span>
<span>messages <span id="messages" data-value="0">0</span></span></header>
<main>
<canvas id="asi" width="80" height="260" title="airspeed tape (TAS, m/s)"></canvas>
<canvas id="adi" width="260" height="260" title="attitude"></canvas>
<canvas id="alt-tape" width="80" height="260" title="altitude tape (m)"></canvas>
<canvas id="vsi" width="60" height="260" title="vertical speed (m/s)"></canvas>
<div class="box" id="wind-box"><h3>wind</h3><canvas id="wind" width="100" height="100" title="north up; the arrow comes from where the wind blows from; white line: heading"></canvas>
<p>from: deg true (as MWV and aviation)</p><table>
<tr><td class="k">from</td><td id="wind_from" data-value="">--</td></tr>
<tr><td class="k">m/s</td><td id="wind_speed" data-value="">--</td></tr>
<tr><td class="k">to N</td><td id="wind_n" data-value="">--</td></tr>
<tr><td class="k">to E</td><td id="wind_e" data-value="">--</td></tr>
</table><p id="wind_state" data-value="">--</p></div>
<div class="box" id="track-box"><h3>track (to scale, north up)</h3><canvas id="track" width="280" height="280"></canvas>
<table>
<tr><td class="k">lat</td><td id="lat" data-value="">--</td><td class="k">lon</td><td id="lon" data-value="">--</td></tr>
<tr><td class="k">alt m</td><td id="alt" data-value="">--</td><td class="k">ground m/s</td><td id="gs" data-value="">--</td></tr>
<tr><td class="k">vN</td><td id="vn" data-value="">--</td><td class="k">vE</td><td id="ve" data-value="">--</td></tr>
<tr><td class="k">vD</td><td id="vd" data-value="">--</td><td class="k">path m</td><td id="path" data-value="0">0</td></tr>
</table></div>
<div class="box" id="status"><table>
<tr><td class="k">roll</td><td id="roll" data-value="">--</td><td class="k">pitch</td><td id="pitch" data-value="">--</td>
<td class="k">heading</td><td id="yaw" data-value="">--</td><td class="k">compass</td><td id="true_heading" data-value="">--</td></tr>
<tr><td class="k">TAS m/s</td><td id="tas" data-value="">--</td><td class="k">CAS m/s</td><td id="cas" data-value="">--</td>
<td class="k">baro alt m</td><td id="baro_alt" data-value="">--</td><td class="k">vs m/s</td><td id="vs" data-value="">--</td></tr>
<tr><td class="k">GPS fix</td><td id="gps_fix" data-value="">--</td><td class="k">sats</td><td id="gps_sats" data-value="">--</td>
<td class="k">hdop</td><td id="gps_hdop" data-value="">--</td><td class="k">OAT C</td><td id="oat" data-value="">--</td></tr>
<tr><td class="k">corrections</td><td id="gps_corrections" data-value="">--</td><td class="k">rejected</td><td id="gps_rejected" data-value="">--</td>
<td class="k">innov. m</td><td id="innovation" data-value="">--</td><td class="k">aligned</td><td id="aligned" data-value="">--</td></tr>
<tr><td class="k">sigma pos m</td><td id="pos_sigma" data-value="">--</td><td class="k">sigma vel</td><td id="vel_sigma" data-value="">--</td>
<td class="k">mag flags</td><td id="mag_flags" data-value="">--</td><td class="k">cpu %</td><td id="cpu" data-value="">--</td></tr>
<tr><td class="k">calibration</td><td id="cal" data-value="" colspan="5">--</td><td class="k">bad lines</td><td id="bad_lines" data-value="0">0</td></tr>
</table></div>

</main>
<script>
"use strict";
const $=id=>document.getElementById(id);
let msgs=0,lastT=-1,track=[],gpsTrack=[],origin=null,pathM=0;
const R=6378137.0,D2R=Math.PI/180;
function fmt(v,d){return (v===null||v===undefined||!isFinite(v))?"--":Number(v).toFixed(d);}
function show(id,v,d,text){const e=$(id);e.dataset.value=(v===null||v===undefined)?"":String(v);e.textContent=text!==undefined?text:fmt(v,d);}
function enu(lat,lon){return [(lon-origin[1])*D2R*R*Math.cos(origin[0]*D2R),(lat-origin[0])*D2R*R];}
function drawAdi(roll,pitch){
  const c=$("adi"),g=c.getContext("2d"),w=c.width,h=c.height,ppd=4;
  g.save();g.clearRect(0,0,w,h);g.translate(w/2,h/2);
  if(roll!==null){g.rotate(-roll*D2R);g.translate(0,pitch*ppd);}
  g.fillStyle="#2a62b8";g.fillRect(-2*w,-2*h,4*w,2*h);g.fillStyle="#7a4b22";g.fillRect(-2*w,0,4*w,2*h);
  g.strokeStyle="#fff";g.fillStyle="#fff";g.lineWidth=1;g.font="10px monospace";
  g.beginPath();g.moveTo(-2*w,0);g.lineTo(2*w,0);g.stroke();
  for(let p=-30;p<=30;p+=10){if(!p)continue;const y=-p*ppd,l=p%20?20:35;g.beginPath();g.moveTo(-l,y);g.lineTo(l,y);g.stroke();g.fillText(String(p),l+3,y+3);}
  g.restore();g.save();g.translate(w/2,h/2);
  g.strokeStyle="#fc0";g.lineWidth=3;g.beginPath();g.moveTo(-60,0);g.lineTo(-20,0);g.lineTo(-10,8);g.moveTo(60,0);g.lineTo(20,0);g.lineTo(10,8);g.stroke();
  g.strokeStyle="#fff";g.lineWidth=1;g.beginPath();g.arc(0,0,110,-150*D2R,-30*D2R);g.stroke();
  for(const a of[-60,-45,-30,-20,-10,0,10,20,30,45,60]){const r=(a-90)*D2R;g.beginPath();g.moveTo(110*Math.cos(r),110*Math.sin(r));g.lineTo(120*Math.cos(r),120*Math.sin(r));g.stroke();}
  if(roll!==null){g.rotate(-roll*D2R);g.fillStyle="#fc0";g.beginPath();g.moveTo(0,-108);g.lineTo(-6,-98);g.lineTo(6,-98);g.fill();}
  g.restore();
  drawRose(g,w,h);
}
let heading=null;
function drawRose(g,w,h){ // compass rose in the lower part of the attitude indicator
  const cx=w/2,cy=h+70,r=105;g.save();g.beginPath();g.rect(0,h-48,w,48);g.clip();g.fillStyle="#000";g.fillRect(0,h-48,w,48);
  g.translate(cx,cy);if(heading!==null)g.rotate(-heading*D2R);g.strokeStyle="#fff";g.fillStyle="#fff";g.font="11px monospace";g.textAlign="center";
  for(let a=0;a<360;a+=10){g.save();g.rotate(a*D2R);g.beginPath();g.moveTo(0,-r);g.lineTo(0,a%30?-r+6:-r+11);g.stroke();
    if(a%30===0)g.fillText({0:"N",90:"E",180:"S",270:"W"}[a]||String(a/10),0,-r+23);g.restore();}
  g.restore();g.fillStyle="#fc0";g.beginPath();g.moveTo(cx,h-48);g.lineTo(cx-6,h-38);g.lineTo(cx+6,h-38);g.fill();
  g.fillStyle="#fff";g.font="bold 12px monospace";g.textAlign="center";g.fillText(heading===null?"---":fmt(heading,0).padStart(3,"0"),cx,h-4);g.textAlign="left";
}
function drawWind(m){ // north-up compass: the arrow starts at the rim where the wind blows from, points downwind
  const c=$("wind"),g=c.getContext("2d"),w=c.width,h=c.height,cx=w/2,cy=h/2,r=w/2-13;
  g.clearRect(0,0,w,h);g.strokeStyle="#fff";g.fillStyle="#fff";g.lineWidth=1;g.font="11px monospace";g.textAlign="center";
  g.beginPath();g.arc(cx,cy,r,0,2*Math.PI);g.stroke();
  for(let a=0;a<360;a+=30){const s=Math.sin(a*D2R),k=-Math.cos(a*D2R);g.beginPath();g.moveTo(cx+r*s,cy+r*k);g.lineTo(cx+(r-6)*s,cy+(r-6)*k);g.stroke();}
  for(const [a,l] of[[0,"N"],[90,"E"],[180,"S"],[270,"W"]])g.fillText(l,cx+(r+9)*Math.sin(a*D2R),cy-(r+9)*Math.cos(a*D2R)+4);
  if(heading!==null){const s=Math.sin(heading*D2R),k=-Math.cos(heading*D2R);g.beginPath();g.moveTo(cx,cy);g.lineTo(cx+0.5*r*s,cy+0.5*r*k);g.stroke();}
  const ok=m&&m.wind_valid&&m.wind_from_deg!==null&&m.wind_speed_mps!==null;c.dataset.fromDeg=ok?String(m.wind_from_deg):"";
  if(ok){const s=Math.sin(m.wind_from_deg*D2R),k=-Math.cos(m.wind_from_deg*D2R),len=Math.min(r-8,14+4*m.wind_speed_mps);
    const x0=cx+r*s,y0=cy+r*k,x1=x0-len*s,y1=y0-len*k;g.strokeStyle="#0ff";g.fillStyle="#0ff";g.lineWidth=3;
    g.beginPath();g.moveTo(x0,y0);g.lineTo(x1,y1);g.stroke();g.beginPath();g.moveTo(x1-6*s,y1-6*k);g.lineTo(x1+5*k,y1-5*s);g.lineTo(x1-5*k,y1+5*s);g.fill();g.lineWidth=1;}
  g.textAlign="left";
}
function drawTape(id,v,step,unit){
  const c=$(id),g=c.getContext("2d"),w=c.width,h=c.height,ppu=60/step;
  g.clearRect(0,0,w,h);g.fillStyle="#fff";g.strokeStyle="#fff";g.font="11px monospace";
  if(v!==null&&isFinite(v)){const lo=Math.floor((v-h/2/ppu)/step)*step;
    for(let x=lo;x<v+h/2/ppu;x+=step/2){const y=h/2-(x-v)*ppu;const major=Math.abs(x/step-Math.round(x/step))<1e-6;
      g.beginPath();g.moveTo(w-(major?14:8),y);g.lineTo(w,y);g.stroke();if(major)g.fillText(String(Math.round(x)),4,y+4);}}
  g.fillStyle="#000";g.fillRect(0,h/2-11,w-4,22);g.strokeStyle="#fc0";g.strokeRect(0,h/2-11,w-4,22);
  g.fillStyle="#fc0";g.font="bold 13px monospace";g.fillText(v===null?"--":fmt(v,1),6,h/2+5);
  g.fillStyle="#000";g.fillRect(0,0,w,16);g.fillStyle="#8cf";g.font="10px monospace";g.fillText(unit,4,12);
}
function drawVsi(vs){
  const c=$("vsi"),g=c.getContext("2d"),w=c.width,h=c.height,full=10;
  g.clearRect(0,0,w,h);g.strokeStyle="#fff";g.fillStyle="#fff";g.font="10px monospace";
  for(const v of[-10,-5,-2,0,2,5,10]){const y=h/2-Math.sign(v)*Math.sqrt(Math.abs(v)/full)*(h/2-14);g.beginPath();g.moveTo(0,y);g.lineTo(8,y);g.stroke();g.fillText(String(v),11,y+4);}
  if(vs!==null&&isFinite(vs)){const cl=Math.max(-full,Math.min(full,vs));const y=h/2-Math.sign(cl)*Math.sqrt(Math.abs(cl)/full)*(h/2-14);
    g.strokeStyle="#fc0";g.lineWidth=3;g.beginPath();g.moveTo(w-4,h/2);g.lineTo(2,y);g.stroke();g.lineWidth=1;}
  g.fillStyle="#8cf";g.fillText("VS m/s",4,12);
}
function drawTrack(){
  const c=$("track"),g=c.getContext("2d"),w=c.width,h=c.height;g.clearRect(0,0,w,h);
  if(!origin||track.length===0)return;
  let x0=1e18,x1=-1e18,y0=1e18,y1=-1e18;
  for(const p of track.concat(gpsTrack)){x0=Math.min(x0,p[0]);x1=Math.max(x1,p[0]);y0=Math.min(y0,p[1]);y1=Math.max(y1,p[1]);}
  const span=Math.max(x1-x0,y1-y0,20),s=(w-30)/span,cx=(x0+x1)/2,cy=(y0+y1)/2;
  const P=p=>[w/2+(p[0]-cx)*s,h/2-(p[1]-cy)*s];
  g.fillStyle="#c84";for(const p of gpsTrack){const q=P(p);g.fillRect(q[0]-1.5,q[1]-1.5,3,3);}
  g.strokeStyle="#4f8";g.lineWidth=2;g.beginPath();track.forEach((p,i)=>{const q=P(p);i?g.lineTo(q[0],q[1]):g.moveTo(q[0],q[1]);});g.stroke();
  const q=P(track[track.length-1]);g.fillStyle="#fff";g.beginPath();g.arc(q[0],q[1],4,0,7);g.fill();
  let k=0,bar=1;while(bar*s<60){k++;bar=[1,2,5][k%3]*Math.pow(10,Math.floor(k/3));}  // 1, 2, 5, 10, 20 ... m
  g.strokeStyle="#fff";g.lineWidth=2;g.beginPath();g.moveTo(10,h-10);g.lineTo(10+bar*s,h-10);g.stroke();
  g.fillStyle="#fff";g.font="11px monospace";g.fillText(bar+" m",12,h-15);
  g.fillStyle="#4f8";g.fillText("solution",w-120,12);g.fillStyle="#c84";g.fillText("GPS",w-50,12);
}
const SLOTS=["accel0","accel1","accel2","accel3","gyro","mag"];
function update(m){
  if(lastT>=0&&m.t_s+1<lastT){track=[];gpsTrack=[];origin=null;pathM=0;}  // a new replay started
  lastT=m.t_s;msgs++;
  $("feed").dataset.state=m.feed||"live";$("feed").textContent=m.feed||"live";
  show("messages",msgs,0,String(msgs));show("t_s",m.t_s,3);$("source").textContent=m.source;
  show("roll",m.roll_deg,1);show("pitch",m.pitch_deg,1);show("yaw",m.yaw_deg,1);show("true_heading",m.true_heading_deg,1);
  show("tas",m.tas_mps,1);show("cas",m.cas_mps,1);show("baro_alt",m.baro_alt_m,1);show("vs",m.vs_mps,2);show("oat",m.oat_c,1);
  show("lat",m.lat_deg,6);show("lon",m.lon_deg,6);show("alt",m.alt_m,1);
  show("vn",m.vn_mps,2);show("ve",m.ve_mps,2);show("vd",m.vd_mps,2);
  const gs=(m.vn_mps===null||m.ve_mps===null)?null:Math.hypot(m.vn_mps,m.ve_mps);show("gs",gs,2);
  show("gps_fix",m.gps_fix,0,["none","no fix","2D","3D"][m.gps_fix]||String(m.gps_fix));show("gps_sats",m.gps_sats,0);show("gps_hdop",m.gps_hdop,1);
  show("gps_corrections",m.gps_corrections,0);show("gps_rejected",m.gps_rejected,0);show("innovation",m.innovation_m,2);
  show("aligned",m.aligned?1:0,0,m.aligned?(m.position_valid?"yes":"attitude only"):"aligning");
  show("pos_sigma",m.pos_sigma_m,2);show("vel_sigma",m.vel_sigma_mps,2);
  show("mag_flags",m.mag_flags,0,m.mag_flags?String(m.mag_flags)+" (disturbed)":(m.heading_valid?"0 (ok)":"0"));show("cpu",m.cpu_load_pct,1);
  if(m.cal_valid_mask===null){show("cal",null,0);}else{const cal=SLOTS.filter((s,i)=>m.cal_valid_mask&(1<<i));
    show("cal",m.cal_valid_mask,0,cal.length?("calibrated: "+cal.join(" ")):"none stored (identity)");}
  if(m.lat_deg!==null&&m.lon_deg!==null){if(!origin)origin=[m.lat_deg,m.lon_deg];const p=enu(m.lat_deg,m.lon_deg);
    const l=track[track.length-1];if(!l||Math.hypot(p[0]-l[0],p[1]-l[1])>0.5){if(l)pathM+=Math.hypot(p[0]-l[0],p[1]-l[1]);track.push(p);if(track.length>20000)track.splice(0,10000);}
    show("path",pathM,0);}
  if(origin&&m.gps_lat_deg!==null&&m.gps_lon_deg!==null){const p=enu(m.gps_lat_deg,m.gps_lon_deg);const l=gpsTrack[gpsTrack.length-1];
    if(!l||l[0]!==p[0]||l[1]!==p[1]){gpsTrack.push(p);if(gpsTrack.length>5000)gpsTrack.splice(0,2500);}}
  show("wind_from",m.wind_from_deg,0);show("wind_speed",m.wind_speed_mps,1);show("wind_n",m.wind_n_mps,2);show("wind_e",m.wind_e_mps,2);
  show("wind_state",m.wind_valid?1:0,0,m.wind_valid?(m.wind_held?"held (GNSS lost)":"estimated"):"no estimate (airspeed update off)");
  show("bad_lines",m.bad_lines,0);
  heading=m.yaw_deg;drawWind(m);drawAdi(m.roll_deg,m.pitch_deg===null?0:m.pitch_deg);
  drawTape("asi",m.tas_mps!==null?m.tas_mps:gs,10,m.tas_mps!==null?"TAS m/s":"GS m/s");
  drawTape("alt-tape",m.alt_m!==null?m.alt_m:m.baro_alt_m,20,m.alt_m!==null?"ALT m":"BARO m");drawVsi(m.vs_mps);drawTrack();
}
let ws=null,retry=null;
const token=new URLSearchParams(location.search).get("token")||"";  // printed by tnav panel; /ws needs it
function connect(){
  retry=null;ws=new WebSocket("ws://"+location.host+"/ws?token="+encodeURIComponent(token));
  ws.onmessage=e=>{try{update(JSON.parse(e.data));}catch(err){console.log(err);}};
  ws.onclose=()=>{$("feed").dataset.state="disconnected";$("feed").textContent="disconnected: reconnecting";if(!retry)retry=setTimeout(connect,1000);};
  ws.onerror=()=>{try{ws.close();}catch(e){}};
}
drawAdi(null,0);drawWind(null);drawTape("asi",null,10,"TAS m/s");drawTape("alt-tape",null,20,"ALT m");drawVsi(null);
if(token){connect();}else{$("feed").dataset.state="no-token";$("feed").textContent="no token: open the address tnav panel printed";}
</script></body></html>
)PANEL";

}  // namespace tn::host::tools::panel
