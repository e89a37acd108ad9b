// DecodeAll: decode every event of an LCM log the way lcm-spy does, and check the result.
//
// lcm-spy finds the message classes by scanning the class path (lcm.spy.LCMTypeDatabase over
// lcm.util.ClassDiscoverer), picks the class by the event's 8-byte fingerprint, and builds the
// object with the class's DataInput constructor. This program does exactly that with lcm.jar and
// devreach_lcmtypes.jar, then checks for every event:
//   - a class was found for the fingerprint, and it is the one devreach's channel carries
//     (DEVREACH_STATUS -> devreach.arm_status_t, ...),
//   - decoding succeeds and re-encoding the object gives back the same bytes,
// and at the end that every required channel had at least one event.
// With --fixture it also recomputes fields from utime as tests/tools/lcm_fixture_pub.c wrote them
// (round k = (utime - 1 s) / 20 ms), to check the decoded values land in the right fields.
//
//   java -cp lcm.jar:devreach_lcmtypes.jar:<classes> DecodeAll LOG [--fixture]
//        [--require CH1,CH2,...]   (default: all six devreach channels; "" for none)
// Exit status 0 when every check passed, 1 otherwise, 2 on a bad command line.

import java.io.ByteArrayOutputStream;
import java.io.DataInput;
import java.io.DataOutputStream;
import java.io.EOFException;
import java.io.IOException;
import java.lang.reflect.Field;
import java.util.Arrays;
import java.util.LinkedHashMap;
import java.util.Map;
import java.util.TreeMap;

import lcm.lcm.LCMDataInputStream;
import lcm.lcm.LCMEncodable;
import lcm.logging.Log;
import lcm.spy.LCMTypeDatabase;

public class DecodeAll {
    static final Map<String, String> CHANNELS = new LinkedHashMap<>();
    static {
        CHANNELS.put("DEVREACH_FIXATION", "devreach.fixation_t");
        CHANNELS.put("DEVREACH_GAZE", "devreach.gaze_request_t");
        CHANNELS.put("DEVREACH_STATUS", "devreach.arm_status_t");
        CHANNELS.put("DEVREACH_TRIAL", "devreach.trial_t");
        CHANNELS.put("DEVREACH_MAP_CELL", "devreach.map_cell_t");
        CHANNELS.put("DEVREACH_SIM_TRUTH", "devreach.sim_truth_t");
    }

    static int failures = 0;

    static void fail(String what) {
        if (failures < 20)
            System.out.println("FAIL: " + what);
        failures++;
    }

    static long fingerprint(byte[] d) {
        long fp = 0;
        for (int i = 0; i < 8 && i < d.length; i++)
            fp = (fp << 8) | (d[i] & 0xffL);
        return fp;
    }

    static Object field(Object o, String name) throws ReflectiveOperationException {
        Field f = o.getClass().getField(name);
        return f.get(o);
    }

    static long asLong(Object o, String name) throws ReflectiveOperationException {
        return ((Number) field(o, name)).longValue();
    }

    // The fixture's formulas (tests/tools/lcm_fixture_pub.c), checked on a few fields per type.
    static void checkFixture(String channel, Object o) throws ReflectiveOperationException {
        long utime = asLong(o, "utime");
        long k = (utime - 1000000L) / 20000L;
        long n = k / 10;
        if (utime < 1000000L || (utime - 1000000L) % 20000L != 0) {
            fail(channel + ": utime " + utime + " is not a fixture round time");
            return;
        }
        switch (channel) {
        case "DEVREACH_FIXATION":
            expect(channel + ".seq", asLong(o, "seq"), k);
            expect(channel + ".kind", asLong(o, "kind"), k % 2);
            break;
        case "DEVREACH_GAZE":
            expect(channel + ".seq", asLong(o, "seq"), k);
            expect(channel + ".look_at", asLong(o, "look_at"), k % 2);
            break;
        case "DEVREACH_STATUS": {
            expect(channel + ".trials", asLong(o, "trials"), n);
            double[] q = (double[]) field(o, "q_rad");
            double want = 0.5 + 0.4 * Math.sin(2.0 * Math.PI * k / 50.0);
            if (Math.abs(q[0] - want) > 1e-12)
                fail(channel + ".q_rad[0] = " + q[0] + ", fixture says " + want);
            double[] c = (double[]) field(o, "c");
            double wc = 0.5 + 0.4 * Math.sin(k / 10.0 + 3.0);
            if (Math.abs(c[3] - wc) > 1e-12)
                fail(channel + ".c[3] = " + c[3] + ", fixture says " + wc);
            break;
        }
        case "DEVREACH_TRIAL":
            expect(channel + ".trial", asLong(o, "trial"), n);
            expect(channel + ".cell", asLong(o, "cell"), (n * 37) % 1024);
            expect(channel + ".duration_us", asLong(o, "duration_us"), 400000 + 1000 * n);
            break;
        case "DEVREACH_MAP_CELL":
            expect(channel + ".index", asLong(o, "index"), (k * 37) % 1024);
            break;
        case "DEVREACH_SIM_TRUTH":
            expect(channel + ".trial", asLong(o, "trial"), n);
            break;
        default:
            break;
        }
    }

    static void expect(String what, long got, long want) {
        if (got != want)
            fail(what + " = " + got + ", fixture says " + want);
    }

    public static void main(String[] args) throws Exception {
        String path = null;
        boolean fixture = false;
        String[] require = CHANNELS.keySet().toArray(new String[0]);
        for (int i = 0; i < args.length; i++) {
            if (args[i].equals("--fixture"))
                fixture = true;
            else if (args[i].equals("--require") && i + 1 < args.length)
                require = args[++i].isEmpty() ? new String[0] : args[i].split(",");
            else if (path == null && !args[i].startsWith("-"))
                path = args[i];
            else {
                System.err.println("usage: DecodeAll LOG [--fixture] [--require CH1,CH2,...]");
                System.exit(2);
            }
        }
        if (path == null) {
            System.err.println("usage: DecodeAll LOG [--fixture] [--require CH1,CH2,...]");
            System.exit(2);
        }

        LCMTypeDatabase db = new LCMTypeDatabase(); // lcm-spy's class-path scan
        Map<String, long[]> stats = new TreeMap<>(); // channel -> {events, decoded}
        Map<String, String> classOf = new TreeMap<>();
        Log log = new Log(path, "r");
        long events = 0;
        while (true) {
            Log.Event ev;
            try {
                ev = log.readNext();
            } catch (EOFException e) {
                break;
            }
            events++;
            long[] st = stats.computeIfAbsent(ev.channel, c -> new long[2]);
            st[0]++;
            String want = CHANNELS.get(ev.channel);
            if (want == null) {
                fail("event " + ev.eventNumber + ": channel " + ev.channel + " is not devreach's");
                continue;
            }
            long fp = fingerprint(ev.data);
            Class<?> cls = db.getClassByFingerprint(fp);
            if (cls == null) {
                fail(ev.channel + ": no class on the class path has fingerprint 0x"
                     + Long.toHexString(fp) + " (lcm-spy would show it undecodable)");
                continue;
            }
            classOf.put(ev.channel, cls.getName());
            if (!cls.getName().equals(want)) {
                fail(ev.channel + " carries " + cls.getName() + ", devreach says " + want);
                continue;
            }
            Object o;
            try {
                o = cls.getConstructor(DataInput.class).newInstance(new LCMDataInputStream(ev.data));
            } catch (ReflectiveOperationException e) {
                fail(ev.channel + ": decoding event " + ev.eventNumber + " failed: " + e.getCause());
                continue;
            }
            ByteArrayOutputStream bos = new ByteArrayOutputStream();
            ((LCMEncodable) o).encode(new DataOutputStream(bos));
            if (!Arrays.equals(bos.toByteArray(), ev.data)) {
                fail(ev.channel + ": event " + ev.eventNumber + " re-encodes to other bytes");
                continue;
            }
            if (fixture)
                checkFixture(ev.channel, o);
            st[1]++;
        }
        log.close();

        for (Map.Entry<String, long[]> e : stats.entrySet())
            System.out.printf("%-20s %-26s %6d events, %6d decoded%n", e.getKey(),
                              classOf.getOrDefault(e.getKey(), "?"), e.getValue()[0],
                              e.getValue()[1]);
        for (String ch : require) {
            long[] st = stats.get(ch);
            if (st == null || st[1] == 0)
                fail("no decoded event on " + ch);
        }
        if (events == 0)
            fail(path + ": no events");
        System.out.println(failures == 0 ? "DecodeAll: OK, " + events + " events decoded"
                                         : "DecodeAll: " + failures + " failures");
        System.exit(failures == 0 ? 0 : 1);
    }
}
