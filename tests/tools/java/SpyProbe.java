// SpyProbe: a Java agent that reads lcm-spy's channel table from inside its window.
//
// Loaded into the JVM that tools/lcm-spy starts (JAVA_TOOL_OPTIONS=-javaagent:spyprobe.jar=ARGS),
// it polls the Swing windows for lcm-spy's JTable and prints every row that changed:
//   SPYROW<TAB>channel<TAB>type<TAB>num msgs<TAB>...   (the table's columns, as lcm-spy shows them)
// and exits the JVM when every required channel shows its devreach type (lcm-spy shows the
// class's simple name: fixation_t for devreach.fixation_t) with at least one
// message and no undecodable one (status 0: "SPYPROBE: OK"), or after the timeout (status 3).
//   ARGS: channels=CH1:type1,CH2:type2,...;timeout=SECONDS
// Before exiting it prints lcm-spy's last decoded object of each channel (SPYLAST lines, its
// public fields) and opens each channel's viewer window as a double click does (SPYWINDOW).
// So tests/tools/test_lcm_spy.py checks what a person sees in lcm-spy's window, through the
// launcher, and not only that a process started.

import java.awt.Component;
import java.awt.Container;
import java.awt.Window;
import java.util.LinkedHashMap;
import java.util.Map;
import javax.swing.JTable;
import javax.swing.SwingUtilities;
import javax.swing.table.TableModel;

public class SpyProbe {
    public static void premain(String args) {
        Map<String, String> want = new LinkedHashMap<>();
        double timeout = 30;
        for (String kv : (args == null ? "" : args).split(";")) {
            if (kv.startsWith("channels=")) {
                for (String c : kv.substring(9).split(",")) {
                    String[] p = c.split(":", 2);
                    if (!p[0].isEmpty())
                        want.put(p[0], p.length > 1 ? p[1] : "");
                }
            } else if (kv.startsWith("timeout=")) {
                timeout = Double.parseDouble(kv.substring(8));
            }
        }
        final double limit = timeout;
        Thread t = new Thread(() -> run(want, limit), "SpyProbe");
        t.setDaemon(true);
        t.start();
    }

    static JTable findTable(Component c) {
        if (c instanceof JTable)
            return (JTable) c;
        if (c instanceof Container) {
            for (Component k : ((Container) c).getComponents()) {
                JTable t = findTable(k);
                if (t != null)
                    return t;
            }
        }
        return null;
    }

    // The table as lcm-spy shows it (header row first), or null when there is none yet. Read on
    // the Swing thread; a read that races lcm-spy's own update of the table is retried later.
    static String[][] snapshot() throws Exception {
        final String[][][] out = new String[1][][];
        SwingUtilities.invokeAndWait(() -> {
            try {
                read(out);
            } catch (RuntimeException e) {
                out[0] = null;
            }
        });
        return out[0];
    }

    static void read(String[][][] out) {
        {
            for (Window w : Window.getWindows()) {
                if (!w.isShowing())
                    continue;
                JTable t = findTable(w);
                if (t == null)
                    continue;
                TableModel m = t.getModel();
                String[][] rows = new String[m.getRowCount() + 1][m.getColumnCount()];
                for (int c = 0; c < m.getColumnCount(); c++)
                    rows[0][c] = m.getColumnName(c);
                for (int r = 0; r < m.getRowCount(); r++)
                    for (int c = 0; c < m.getColumnCount(); c++)
                        rows[r + 1][c] = String.valueOf(m.getValueAt(r, c));
                out[0] = rows;
                return;
            }
        }
    }

    // lcm-spy's own objects: the last message it decoded on each channel (ChannelData.last),
    // printed field by field as SPYLAST lines, and the viewer window it opens on a double
    // click (Spy.createViewer), listed as SPYWINDOW lines. Reached by reflection from the
    // table's model (lcm.util.TableSorter -> Spy$ChannelTableModel -> Spy) of Debian's 1.3.1.
    static Object fieldOf(Object o, String name) throws Exception {
        for (Class<?> c = o.getClass(); c != null; c = c.getSuperclass()) {
            try {
                java.lang.reflect.Field f = c.getDeclaredField(name);
                f.setAccessible(true);
                return f.get(o);
            } catch (NoSuchFieldException e) {
                // try the superclass
            }
        }
        throw new NoSuchFieldException(name);
    }

    static Object findSpy() throws Exception {
        final Object[] model = new Object[1];
        SwingUtilities.invokeAndWait(() -> {
            for (Window w : Window.getWindows()) {
                JTable t = findTable(w);
                if (t != null && model[0] == null)
                    model[0] = t.getModel();
            }
        });
        Object m = model[0];
        for (int depth = 0; m != null && depth < 4; depth++) {
            if (m.getClass().getName().equals("lcm.spy.Spy"))
                return m;
            Object next = null;
            for (Class<?> c = m.getClass(); c != null && next == null; c = c.getSuperclass()) {
                for (java.lang.reflect.Field f : c.getDeclaredFields()) {
                    f.setAccessible(true);
                    Object v = f.get(m);
                    if (v == null || v == m)
                        continue;
                    if (f.getName().startsWith("this$") || v instanceof TableModel) {
                        next = v;
                        if (v.getClass().getName().equals("lcm.spy.Spy"))
                            break;
                    }
                }
            }
            m = next;
        }
        return null;
    }

    static String describe(Object o) throws Exception {
        StringBuilder b = new StringBuilder();
        for (java.lang.reflect.Field f : o.getClass().getFields()) {
            if (java.lang.reflect.Modifier.isStatic(f.getModifiers()))
                continue;
            Object v = f.get(o);
            String sv;
            if (v instanceof double[])
                sv = java.util.Arrays.toString((double[]) v);
            else if (v instanceof long[])
                sv = java.util.Arrays.toString((long[]) v);
            else if (v instanceof int[])
                sv = java.util.Arrays.toString((int[]) v);
            else
                sv = String.valueOf(v);
            b.append(b.length() == 0 ? "" : ";").append(f.getName()).append('=').append(sv);
        }
        return b.toString();
    }

    static void inspect(Map<String, String> want) {
        try {
            Object spy = findSpy();
            if (spy == null) {
                System.out.println("SPYPROBE: lcm-spy's Spy object not found");
                return;
            }
            Map<?, ?> channels = (Map<?, ?>) fieldOf(spy, "channelMap");
            java.lang.reflect.Method viewer =
                spy.getClass().getDeclaredMethod("createViewer", Class.forName("lcm.spy.ChannelData"));
            viewer.setAccessible(true);
            for (String ch : want.keySet()) {
                Object cd = channels.get(ch);
                Object last = cd == null ? null : fieldOf(cd, "last");
                System.out.println("SPYLAST\t" + ch + "\t"
                                   + (last == null ? "null" : last.getClass().getName() + "\t"
                                                                  + describe(last)));
                if (cd != null) {
                    final Object fcd = cd;
                    SwingUtilities.invokeAndWait(() -> {
                        try {
                            viewer.invoke(spy, fcd);
                        } catch (ReflectiveOperationException e) {
                            System.out.println("SPYPROBE: createViewer failed: " + e);
                        }
                    });
                }
            }
            Thread.sleep(700);
            SwingUtilities.invokeAndWait(() -> {
                for (Window w : Window.getWindows())
                    if (w.isShowing() && w instanceof java.awt.Frame)
                        System.out.println("SPYWINDOW\t" + ((java.awt.Frame) w).getTitle());
            });
        } catch (Exception e) {
            System.out.println("SPYPROBE: inspecting lcm-spy failed: " + e);
        }
    }

    static int col(String[] header, String name) {
        for (int i = 0; i < header.length; i++)
            if (header[i] != null && header[i].trim().equalsIgnoreCase(name))
                return i;
        return -1;
    }

    static void run(Map<String, String> want, double timeout) {
        long end = System.nanoTime() + (long) (timeout * 1e9);
        Map<String, String> printed = new LinkedHashMap<>();
        boolean sawWindow = false;
        try {
            while (System.nanoTime() < end) {
                Thread.sleep(250);
                String[][] rows = snapshot();
                if (rows == null)
                    continue;
                if (!sawWindow) {
                    System.out.println("SPYHEADER\t" + String.join("\t", rows[0]));
                    sawWindow = true;
                }
                int cCh = col(rows[0], "Channel"), cType = col(rows[0], "Type");
                int cNum = col(rows[0], "Num Msgs"), cBad = col(rows[0], "Undecodable");
                if (cCh < 0 || cType < 0 || cNum < 0) {
                    System.out.println("SPYPROBE: unexpected columns; lcm-spy changed?");
                    System.exit(4);
                }
                int ok = 0;
                for (int r = 1; r < rows.length; r++) {
                    String ch = rows[r][cCh];
                    String line = String.join("\t", rows[r]);
                    // print a row again when its channel's type or error count changes
                    String key = rows[r][cType] + "|"
                                 + (cBad >= 0 && rows[r][cBad].trim().equals("0") ? "ok" : "bad");
                    if (!key.equals(printed.get(ch))) {
                        System.out.println("SPYROW\t" + line);
                        printed.put(ch, key);
                    }
                    String type = want.get(ch);
                    long n = 0;
                    try {
                        n = Long.parseLong(rows[r][cNum].trim());
                    } catch (NumberFormatException e) {
                        n = 0;
                    }
                    String bad = cBad >= 0 ? rows[r][cBad].trim() : "0";
                    String shown = rows[r][cType].trim(); // lcm-spy shows the simple name
                    if (type != null && !shown.isEmpty()
                        && (shown.equals(type) || type.endsWith("." + shown)) && n > 0
                        && bad.equals("0"))
                        ok++;
                }
                if (ok == want.size()) {
                    for (int r = 1; r < rows.length; r++)
                        System.out.println("SPYFINAL\t" + String.join("\t", rows[r]));
                    inspect(want);
                    System.out.println("SPYPROBE: OK " + ok + " channels decoded");
                    System.out.flush();
                    System.exit(0);
                }
            }
            System.out.println("SPYPROBE: TIMEOUT" + (sawWindow ? "" : " (no lcm-spy table seen)"));
            System.out.flush();
            System.exit(3);
        } catch (Exception e) {
            System.out.println("SPYPROBE: error " + e);
            System.out.flush();
            System.exit(5);
        }
    }
}
