#!/usr/bin/env python3
"""Writes a short DataFlash log in the layout of newer ArduPilot firmware (4.x: TimeUS, instance fields I and C,
FMTU units and multipliers with their UNIT and MULT tables, GPA accuracies, IMT increments, XKF1/XKF2, ORGN), and
prints the physical values it encoded, for tests/host_sim/flightlog/test_flight_log_modern.cpp (struct module only; the
layouts follow ArduPilot's libraries/AP_Logger/LogStructure.h and AP_*_Logging message tables).

  dataflash_modern.py OUT.bin      prints lines "<record> <field> <value>" (SI: s, rad/s, m/s^2, deg, m, m/s,
                                   uT, Pa, degC) of the values written
"""
import struct
import sys

CH = {'b': 'b', 'B': 'B', 'h': 'h', 'H': 'H', 'i': 'i', 'I': 'I', 'f': 'f', 'd': 'd', 'n': '4s', 'N': '16s',
      'Z': '64s', 'c': 'h', 'C': 'H', 'e': 'i', 'E': 'I', 'L': 'i', 'M': 'B', 'q': 'q', 'Q': 'Q', 'a': '32h'}
out = bytearray()
types = {}


def fmt(t, name, f, cols, units=None, mults=None):
    length = 3 + struct.calcsize('<' + ''.join(CH[c] for c in f))
    types[name] = (t, f)
    out.extend(b'\xa3\x95\x80' + struct.pack('<BB4s16s64s', t, length, name.encode(), f.encode(), cols.encode()))
    if units is not None:
        msg('FMTU', 0, t, units.encode(), mults.encode())


def msg(name, *v):
    t, f = types[name]
    vals = []
    k = 0
    for c in f:
        if c == 'a':
            vals.extend(v[k])
        else:
            vals.append(v[k])
        k += 1
    out.extend(b'\xa3\x95' + bytes([t]) + struct.pack('<' + ''.join(CH[c] for c in f), *vals))


def show(rec, field, value):
    print('%s %s %.12g' % (rec, field, value))


fmt(129, 'UNIT', 'QbZ', 'TimeUS,Id,Label')
fmt(130, 'MULT', 'Qbd', 'TimeUS,Id,Mult')
fmt(131, 'FMTU', 'QBNN', 'TimeUS,FmtType,UnitIds,MultIds')
for uid, label in (('s', 's'), ('#', 'instance'), ('E', 'rad/s'), ('o', 'm/s/s'), ('O', 'degC'), ('G', 'Gauss'),
                   ('m', 'm'), ('n', 'm/s'), ('D', 'deglatitude'), ('U', 'deglongitude'), ('d', 'deg'),
                   ('h', 'degheading'), ('P', 'Pa'), ('r', 'rad'), ('-', '')):
    msg('UNIT', 0, ord(uid), label.encode())
for mid, mult in (('-', 0.0), ('F', 1e-6), ('C', 1e-3), ('B', 1e-2), ('G', 1e-7), ('0', 1.0), ('?', 1.0)):
    msg('MULT', 0, ord(mid), mult)
fmt(132, 'IMU', 'QBffffffIIfBBHH', 'TimeUS,I,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,EG,EA,T,GH,AH,GHz,AHz',
    's#EEEooo--O--zz', 'F-000000-----00')
fmt(133, 'IMT', 'QBfffffffff', 'TimeUS,I,DelT,DelvT,DelaT,DelAX,DelAY,DelAZ,DelVX,DelVY,DelVZ',
    's#sssrrrnnn', 'F-000000000')
fmt(134, 'GPS', 'QBBIHBcLLiffffB', 'TimeUS,I,Status,GMS,GWk,NSats,HDop,Lat,Lng,Alt,Spd,GCrs,VZ,Yaw,U',
    's#-s-S-DUmnhnh-', 'F--C--BGGB000--')
fmt(135, 'GPA', 'QBCCCCfBIHf', 'TimeUS,I,VDop,HAcc,VAcc,SAcc,YAcc,VV,SMS,Delta,Und', 's#mmmnd-ssm', 'F-BBBB0-CC0')
fmt(136, 'MAG', 'QBhhhhhhhhhBI', 'TimeUS,I,MagX,MagY,MagZ,OfsX,OfsY,OfsZ,MOX,MOY,MOZ,Health,S',
    's#GGGGGGGGG-s', 'F-CCCCCCCCC-F')
fmt(137, 'BARO', 'QBffcfIffB', 'TimeUS,I,Alt,Press,Temp,CRt,SMS,Offset,GndTemp,Health', 's#mPOnsmO-', 'F-00B0C?0-')
fmt(138, 'ARSP', 'QBffcff', 'TimeUS,I,Airspeed,DiffPress,Temp,RawPress,Offset', 's#nPOPP', 'F-00B00')
fmt(139, 'XKF1', 'QBccCfffffffccce', 'TimeUS,C,Roll,Pitch,Yaw,VN,VE,VD,dPD,PN,PE,PD,GX,GY,GZ,OH',
    's#ddhnnnnmmmkkkm', 'F-BBB0000000BBBB')
fmt(140, 'XKF2', 'QBccccchhhhhh', 'TimeUS,C,AX,AY,AZ,VWN,VWE,MN,ME,MD,MX,MY,MZ', 's#---nnGGGGGG', 'F-BBBBBCCCCCC')
fmt(141, 'ORGN', 'QBLLe', 'TimeUS,Type,Lat,Lng,Alt', 's#DUm', 'F-GGB')
fmt(142, 'PARM', 'QNf', 'TimeUS,Name,Value')
fmt(143, 'MSG', 'QZ', 'TimeUS,Message')
# every format character: two types (a Format holds at most 16)
fmt(144, 'ALL1', 'QbBhHiIfdnNZcCeE', 'TimeUS,b,B,h,H,i,I,f,d,n,N,Z,c,C,e,E')
fmt(145, 'ALL2', 'QLMqa', 'TimeUS,L,M,q,a')

msg('MSG', 1000, b'ArduPlane V4.5.7 (12345678)')
msg('PARM', 2000, b'ARSPD_RATIO', 1.9936)
msg('ORGN', 3000, 0, -353623734, 1491658453, 58412)
show('origin', 'lat_deg', -35.3623734)
show('origin', 'lon_deg', 149.1658453)
show('origin', 'alt_m', 584.12)
for k in range(5):
    t_us = 10_000_000 + k * 20_000
    for inst in (0, 1):
        g = (0.01 * k + inst, -0.02, 0.5)
        a = (0.1, -0.2 * inst, -9.81)
        msg('IMU', t_us, inst, *g, *a, 0, 0, 40.5 + inst, 1, 1, 1000, 1000)
        f32 = lambda x: struct.unpack('<f', struct.pack('<f', x))[0]
        if k == 4:
            show('imu%d' % inst, 't_s', t_us * 1e-6)
            for ax, v in zip('xyz', g):
                show('imu%d' % inst, 'gyro_' + ax, f32(v))
            for ax, v in zip('xyz', a):
                show('imu%d' % inst, 'accel_' + ax, f32(v))
            show('imu%d' % inst, 'temperature_c', f32(40.5 + inst))
    msg('IMT', t_us, 0, 0.02, 0.02, 0.0201, 1e-4 * k, 2e-4, -3e-4, 0.002, -0.001, -0.1962)
    if k == 4:
        show('imt0', 'dt_s', f32(0.0201))
        show('imt0', 'dtheta_x', f32(4e-4))
        show('imt0', 'dvel_z', f32(-0.1962))
t_us = 10_050_000
msg('GPS', t_us, 0, 6, 345_600_200, 2300, 14, 121, -353620001, 1491650002, 59123, 12.5, 90.0, -1.25, 0.0, 1)
msg('GPA', t_us + 1000, 0, 150, 83, 140, 25, 0.0, 1, 123, 200, 0.0)
show('gps0', 't_s', t_us * 1e-6)
show('gps0', 'fix_type', 6)
show('gps0', 'num_sats', 14)
show('gps0', 'hdop', 1.21)
show('gps0', 'lat_deg', -35.3620001)
show('gps0', 'lon_deg', 149.1650002)
show('gps0', 'alt_msl_m', 591.23)
show('gps0', 'vel_n', 0.0)
show('gps0', 'vel_e', 12.5)
show('gps0', 'vel_d', -1.25)
show('gps0', 'week', 2300)
show('gps0', 'tow_s', 345600.2)
show('gps0', 'hacc_m', 0.83)
show('gps0', 'vacc_m', 1.40)
show('gps0', 'sacc_mps', 0.25)
msg('MAG', t_us, 1, 215, -12, 430, 0, 0, 0, 0, 0, 0, 1, 0)
show('mag1', 'x_ut', 21.5)
show('mag1', 'y_ut', -1.2)
show('mag1', 'z_ut', 43.0)
msg('BARO', t_us, 0, 12.25, 95000.5, 2150, 0.0, 0, 0.0, 20.0, 1)
show('baro0', 'alt_m', 12.25)
show('baro0', 'pressure_pa', 95000.5)
show('baro0', 'temperature_c', 21.5)
msg('ARSP', t_us, 0, 23.5, 331.25, 1825, 331.25, 1.5)
show('arsp0', 'ias_mps', 23.5)
show('arsp0', 'diff_pressure_pa', 331.25)
show('arsp0', 'temperature_c', 18.25)
msg('XKF1', t_us, 0, 1050, -230, 35000, 1.5, 12.25, -0.75, 0.0, 10.5, -20.25, -3.5, 1, 2, 3, 0)
msg('XKF1', t_us, 1, 1000, -200, 34000, 1.0, 12.0, -0.5, 0.0, 10.0, -20.0, -3.0, 1, 2, 3, 0)
show('xkf1', 'roll_deg', 10.5)
show('xkf1', 'pitch_deg', -2.3)
show('xkf1', 'yaw_deg', 350.0)
show('xkf1', 'vel_n', 1.5)
show('xkf1', 'pos_n', 10.5)
show('xkf1', 'pos_d', -3.5)
msg('XKF2', t_us, 0, 0, 0, 0, 325, -150, 0, 0, 0, 0, 0, 0)
show('xkf2', 'wind_n', 3.25)
show('xkf2', 'wind_e', -1.5)
msg('ALL1', t_us, -5, 250, -30000, 60000, -2000000000, 4000000000, 1.5, 2.25, b'abcd', b'sixteen-chars-ok', b'z' * 64,
    -12345, 54321, -123456789, 3123456789)
msg('ALL2', t_us, -353623734, 7, -(2 ** 62), list(range(-16, 16)))
with open(sys.argv[1], 'wb') as f:
    f.write(out)
