// lcm-spy's own window and decoder (lcm.spy.Spy from Debian's lcm.jar) on a bus for a while, then
// the channels it lists with the type each was decoded as: the headless check behind
// `scripts/rig spy --check`. In package lcm.spy to read the Spy's channel list, which is
// package-private.
//   java -cp lcm.jar:...:ffrig_lcmtypes.jar:ffrig_spycheck.jar lcm.spy.SpyCheck URL SECONDS
//        [--screenshot SCREENSHOT.png] CHANNEL=TYPE...
// The CHANNEL=TYPE pairs are the rig's channel table (rig/channels.hpp, as `ffrig-status
// --channels --json` prints it; scripts/rig passes it), so this check keeps no list of its own.
// Saves a picture of the spy window (its Swing contents drawn off screen) if asked, prints
// "CHANNEL TYPE received N errors E" per channel lcm-spy lists (TYPE "?" when not decoded, and a
// note when the channel is not in the table or not decoded as its table type) and exits 0 if at
// least one table channel was seen and every channel seen is in the table and was decoded as
// ffrig_lcm.TYPE without errors, 1 otherwise (the rig's bus carries the rig's channels only).
package lcm.spy;

import java.awt.Frame;
import java.awt.Graphics2D;
import java.awt.image.BufferedImage;
import java.io.File;
import java.util.ArrayList;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;

public class SpyCheck {
  public static void main(String[] args) throws Exception {
    if (args.length < 3) {
      System.err.println("usage: SpyCheck URL SECONDS [--screenshot SCREENSHOT.png] CHANNEL=TYPE...");
      System.exit(2);
    }
    String url = args[0];
    long millis = (long) (Double.parseDouble(args[1]) * 1000);
    String screenshot = null;
    Map<String, String> table = new LinkedHashMap<String, String>();  // channel -> ffrig_lcm type
    for (int i = 2; i < args.length; ++i) {
      if (args[i].equals("--screenshot") && i + 1 < args.length) {
        screenshot = args[++i];
        continue;
      }
      int eq = args[i].indexOf('=');
      if (eq <= 0) {
        System.err.println("SpyCheck: " + args[i] + " is not CHANNEL=TYPE");
        System.exit(2);
      }
      table.put(args[i].substring(0, eq), "ffrig_lcm." + args[i].substring(eq + 1));
    }
    if (table.isEmpty()) {
      System.err.println("SpyCheck: no channel table given (CHANNEL=TYPE...)");
      System.exit(2);
    }
    Spy spy = new Spy(url);
    Thread.sleep(millis);
    if (screenshot != null) saveWindow(screenshot);
    List<ChannelData> channels = null;
    for (int attempt = 0; channels == null; ++attempt) {
      try {
        channels = new ArrayList<ChannelData>(spy.channelList);
      } catch (java.util.ConcurrentModificationException e) {
        if (attempt > 100) throw e;
      }
    }
    int seen = 0, bad = 0, strangers = 0;
    for (ChannelData cd : channels) {
      String type = cd.cls == null ? "?" : cd.cls.getName();
      String expected = table.get(cd.name);
      String note = "";
      if (expected == null) {
        ++strangers;
        note = " (not in the channel table)";
      } else {
        ++seen;
        if (!type.equals(expected) || cd.nerrors > 0) {
          ++bad;
          if (!type.equals(expected)) note = " (the channel table says " + expected + ")";
        }
      }
      System.out.println(cd.name + " " + type + " received " + cd.nreceived + " errors "
          + cd.nerrors + note);
    }
    System.out.println("spycheck: " + seen + " of the " + table.size() + " table channels seen, "
        + (seen - bad) + " decoded as their table type, " + bad + " not; " + strangers
        + " channels not in the table");
    System.out.flush();
    System.exit(seen > 0 && bad == 0 && strangers == 0 ? 0 : 1);
  }

  /** Draws lcm-spy's window ("LCM Spy") into a PNG, on the Swing thread. */
  static void saveWindow(String path) throws Exception {
    final BufferedImage[] image = new BufferedImage[1];
    javax.swing.SwingUtilities.invokeAndWait(new Runnable() {
      public void run() {
        for (Frame f : Frame.getFrames()) {
          if (!f.isVisible() || !(f instanceof javax.swing.JFrame)) continue;
          java.awt.Container content = ((javax.swing.JFrame) f).getContentPane();
          image[0] = new BufferedImage(content.getWidth(), content.getHeight(),
              BufferedImage.TYPE_INT_RGB);
          Graphics2D g = image[0].createGraphics();
          content.printAll(g);
          g.dispose();
          return;
        }
      }
    });
    if (image[0] == null) throw new IllegalStateException("no lcm-spy window to draw");
    javax.imageio.ImageIO.write(image[0], "png", new java.io.File(path));
    System.out.println("spycheck: window picture " + path);
  }
}
